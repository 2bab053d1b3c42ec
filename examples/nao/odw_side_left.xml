<!-- expect: nothing -->
<behavior name="OdwSideLeft" type="odw" robot="nao">
    <param name="kp" value="4" min="0" max="20" />
    <param name="kd" value="0.1" min="0" max="2" />
    <walk psi="0.15" ar="-0.07" kp="$kp" kd="$kd" />
</behavior>
