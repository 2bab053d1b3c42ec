<!--
  FCP's pose "Zero" (behaviors/Poses.py of FCPCodebase: every joint 0, the arms down by their
  sides) as a behavior of FCP's slot dialect, held for 1 s. FCP's Get_Up holds it until the
  robot is still before it starts Get_Up_Front or Get_Up_Back ("starting from Zero pose", as their
  descriptions say); run it before them as their preparation:
    mdlc eval tests/data/fcpcodebase/r0/Get_Up_Back.xml, metric getup, start face-up, server
    simspark, prep examples/nao/fcp/zero.xml, then examples/nao/fcp/zero_bent_knees.xml
-->
<behavior description="Zero: neutral pose, held 1 s" auto_head="0" robot="nao">
    <slot delta="1.0">
        <move id="0" angle="0"/>
        <move id="1" angle="0"/>
        <move id="2" angle="0"/>
        <move id="3" angle="0"/>
        <move id="4" angle="0"/>
        <move id="5" angle="0"/>
        <move id="6" angle="0"/>
        <move id="7" angle="0"/>
        <move id="8" angle="0"/>
        <move id="9" angle="0"/>
        <move id="10" angle="0"/>
        <move id="11" angle="0"/>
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
