<!-- placeholder: the MJCF model of NAO type 4 arrives with issue 10 -->
<mujoco model="nao4"/>
