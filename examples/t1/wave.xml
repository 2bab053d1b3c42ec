<!--
  A wave for the Booster T1 as a partial Fourier series (eq. 6.7): the right upper arm points
  sideways, a little above the shoulder (shoulder roll -10 deg; +77 hangs it down, 0 is the
  T-pose), the forearm points up, and the forearm swings 30 deg to either side once a second.

  The T1's arm joints (robots/t1.toml), checked by forward kinematics of the shipped model: the
  "elbow yaw" is the elbow's bend (right arm: + bends the forearm forward), the "elbow pitch"
  twists the upper arm about its own axis. So elbow pitch -90 turns the bend upwards, and elbow
  yaw 90 +- 30 moves the hand from 0.27 m to 0.40 m to the right of the torso, 0.36-0.38 m above
  it. Peak speed 188 deg/s at the elbow, under the 351.77 deg/s of robots/t1.toml.

  The legs, the other arm, the head and the waist hold the standing posture of stand.xml
  (docs/protocols/rcssservermj.md §10.1) as constant terms (amplitude 0), so the robot keeps
  standing. Start it from stand.xml: the first target raises the arm from hanging at once, and
  the runtime's speed limit brings it up.
-->
<behavior name="T1Wave" type="fourier" robot="t1">

    <fourier joint="RElbowYaw">
        <sine amplitude="30" period="1" offset="90" />
    </fourier>
    <fourier joint="RElbowPitch"><sine amplitude="0" period="1" offset="-90" /></fourier>
    <fourier joint="RShoulderRoll"><sine amplitude="0" period="1" offset="-10" /></fourier>
    <fourier joint="RShoulderPitch"><sine amplitude="0" period="1" offset="0" /></fourier>

    <fourier joint="HeadYaw"><sine amplitude="0" period="1" offset="0" /></fourier>
    <fourier joint="HeadPitch"><sine amplitude="0" period="1" offset="0" /></fourier>
    <fourier joint="Waist"><sine amplitude="0" period="1" offset="0" /></fourier>
    <fourier joint="LShoulderPitch"><sine amplitude="0" period="1" offset="11.5" /></fourier>
    <fourier joint="LShoulderRoll"><sine amplitude="0" period="1" offset="-77" /></fourier>
    <fourier joint="LElbowPitch"><sine amplitude="0" period="1" offset="0" /></fourier>
    <fourier joint="LElbowYaw"><sine amplitude="0" period="1" offset="-28.6" /></fourier>
    <fourier joint="LHipPitch"><sine amplitude="0" period="1" offset="-11.5" /></fourier>
    <fourier joint="RHipPitch"><sine amplitude="0" period="1" offset="-11.5" /></fourier>
    <fourier joint="LKnee"><sine amplitude="0" period="1" offset="22.9" /></fourier>
    <fourier joint="RKnee"><sine amplitude="0" period="1" offset="22.9" /></fourier>
    <fourier joint="LAnklePitch"><sine amplitude="0" period="1" offset="-11.5" /></fourier>
    <fourier joint="RAnklePitch"><sine amplitude="0" period="1" offset="-11.5" /></fourier>

</behavior>
