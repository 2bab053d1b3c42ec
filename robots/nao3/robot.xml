<!-- placeholder: the MJCF model of NAO type 3 arrives with issue 10 -->
<mujoco model="nao3"/>
