<!-- placeholder: the MJCF model of NAO type 1 arrives with issue 10 -->
<mujoco model="nao1"/>
