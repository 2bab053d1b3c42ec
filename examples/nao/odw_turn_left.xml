<!--
  Turn on the spot counter-clockwise with the Omnidirectional Walking CPG (thesis §6.4, eq.
  6.8-6.33; §7.2.3): (a_y, Psi) = (+0.25, 0.15), the mirror of §7.2.3's right turn (-0.25,
  0.15), Table 7.8's stage values. The thesis measured about 12 deg/s (a full turn in about
  30 s, Table 7.14, Figure 7.32). The right turn is this file mirrored (`mdlc mirror`).

  Readings (docs/semantics.md, "The omnidirectional walk"): lambda = +1 for the left leg, so that
  a_y > 0 turns left as §7.2.3 says; eq. 6.25 with 0.1 |a_y| (so that the right turn is this
  turn's mirror image) and outwards; eq. 6.22 with 1 - cos|a_p|; the exact solution of the NAO's
  leg. The NAO's hip yaw-pitch turns a foot outwards only (-90..1 degrees), so each leg turns
  only while it is toes out: half of the commanded yaw swing is clamped away. PID gains by
  measuring, 2 runs each: kp 6 (kp 4: 11.4 deg/s, 6: 17.5, 8: 21.6 with the torso oscillating
  31 deg/s instead of 24), kd 0.1.

  Measured on rcssservermj, nao0, velocity control:
    mdlc eval examples/nao/odw_turn_left.xml with the options metric turn, runs 10, jobs 1 (each
    option after its two hyphens, which an XML comment cannot hold):
    angular velocity 17.4 +- 0.0 deg/s counter-clockwise (10 runs), falls 0 of 10; torso oscillation 24.1 +- 0.0 deg/s
-->
<behavior name="OdwTurnLeft" type="odw" robot="nao">
    <param name="kp" value="6" min="0" max="20" />
    <param name="kd" value="0.1" min="0" max="2" />
    <walk psi="0.15" ay="0.25" kp="$kp" kd="$kd" />
</behavior>
