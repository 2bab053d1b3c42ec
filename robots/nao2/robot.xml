<!-- placeholder: the MJCF model of NAO type 2 arrives with issue 10 -->
<mujoco model="nao2"/>
