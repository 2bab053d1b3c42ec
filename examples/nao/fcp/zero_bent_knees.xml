<!--
  FCP's pose "Zero_Bent_Knees" (behaviors/Poses.py of FCPCodebase: hips 30°, knees −60°, ankles
  30°, the arms down) as a behavior of FCP's slot dialect, reached at once (one cycle, then FCP's
  step rule at up to 7.03° a cycle). After FCP's back get-up it is what the next behavior must do
  at once, as FCP's agent goes on to its walk: without it the robot tips over backwards from the
  get-up's last crouch.
    mdlc eval tests/data/fcpcodebase/r0/Get_Up_Back.xml, metric getup, start face-up, server
    simspark, prep examples/nao/fcp/zero.xml, then examples/nao/fcp/zero_bent_knees.xml
-->
<behavior description="Zero_Bent_Knees: neutral pose, bent knees" auto_head="0" robot="nao">
    <slot delta="0.02">
        <move id="0" angle="0"/>
        <move id="1" angle="0"/>
        <move id="2" angle="0"/>
        <move id="3" angle="0"/>
        <move id="4" angle="0"/>
        <move id="5" angle="0"/>
        <move id="6" angle="30"/>
        <move id="7" angle="30"/>
        <move id="8" angle="-60"/>
        <move id="9" angle="-60"/>
        <move id="10" angle="30"/>
        <move id="11" angle="30"/>
        <move id="12" angle="0"/>
        <move id="13" angle="0"/>
        <move id="14" angle="-90"/>
        <move id="15" angle="-90"/>
        <move id="16" angle="0"/>
        <move id="17" angle="0"/>
        <move id="18" angle="90"/>
        <move id="19" angle="90"/>
        <move id="20" angle="0"/>
        <move id="21" angle="0"/>
    </slot>
</behavior>
