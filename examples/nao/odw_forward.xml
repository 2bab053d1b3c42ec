<!-- expect: nothing -->
<behavior name="OdwForward" type="odw" robot="nao">
    <param name="kp" value="4" min="0" max="20" />
    <param name="kd" value="0.1" min="0" max="2" />
    <walk psi="0.1" ap="0.25" kp="$kp" kd="$kd" />
</behavior>
