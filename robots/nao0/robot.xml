<!-- placeholder: the MJCF model of NAO type 0 arrives with issue 10 -->
<mujoco model="nao0"/>
