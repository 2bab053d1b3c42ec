<!--
  Stand still in the zero pose: every joint of the NAO at 0 for two seconds (eval places the
  robot standing in that pose, so this holds it where it stands). A behavior whose measures are
  known: a walk of 0 m/s, a turn of 0 deg/s, a ball left where it lies, no fall, and no get-up
  from lying. The tests run it on both servers.
-->
<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent">
<behavior name="Stand" type="slot" robot="nao">

    <slot name="zero" delta="2000">
        <move id="&Head1;" angle="0" />
        <move id="&Head2;" angle="0" />
        <move id="&LHip;" angle="0" />
        <move id="&RHip;" angle="0" />
        <move id="&LThigh1;" angle="0" />
        <move id="&RThigh1;" angle="0" />
        <move id="&LThigh2;" angle="0" />
        <move id="&RThigh2;" angle="0" />
        <move id="&LKnee;" angle="0" />
        <move id="&RKnee;" angle="0" />
        <move id="&LAnkle1;" angle="0" />
        <move id="&RAnkle1;" angle="0" />
        <move id="&LAnkle2;" angle="0" />
        <move id="&RAnkle2;" angle="0" />
        <move id="&LShoulder1;" angle="0" />
        <move id="&RShoulder1;" angle="0" />
        <move id="&LShoulder2;" angle="0" />
        <move id="&RShoulder2;" angle="0" />
        <move id="&LUpperArm;" angle="0" />
        <move id="&RUpperArm;" angle="0" />
        <move id="&LElbow;" angle="0" />
        <move id="&RElbow;" angle="0" />
    </slot>

</behavior>
