<!-- Reacher: a two-link planar arm (joint0 unlimited, joint1 within ±3 rad) driven by
     two motors of gear 200 towards a target placed by two slide joints.
     No geom collides (contype 0 everywhere). Units: m, kg, s, rad. -->
<mujoco model="reacher">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option gravity="0 0 -9.81" integrator="RK4" timestep="0.01"/>
  <default>
    <joint armature="1" damping="1" limited="true"/>
    <geom contype="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
  </default>
  <worldbody>
    <!-- Arena: visual only. -->
    <geom name="ground" type="plane" pos="0 0 0" size="1 1 10" contype="0" conaffinity="0" rgba="0.9 0.9 0.9 1"/>
    <geom name="sideS" type="capsule" fromto="-0.3 -0.3 0.01 0.3 -0.3 0.01" size="0.02" conaffinity="0" rgba="0.9 0.4 0.6 1"/>
    <geom name="sideE" type="capsule" fromto="0.3 -0.3 0.01 0.3 0.3 0.01" size="0.02" conaffinity="0" rgba="0.9 0.4 0.6 1"/>
    <geom name="sideN" type="capsule" fromto="-0.3 0.3 0.01 0.3 0.3 0.01" size="0.02" conaffinity="0" rgba="0.9 0.4 0.6 1"/>
    <geom name="sideW" type="capsule" fromto="-0.3 -0.3 0.01 -0.3 0.3 0.01" size="0.02" conaffinity="0" rgba="0.9 0.4 0.6 1"/>
    <geom name="root" type="cylinder" fromto="0 0 0 0 0 0.02" size="0.011" contype="0" conaffinity="0" rgba="0.9 0.4 0.6 1"/>

    <body name="body0" pos="0 0 0.01">
      <joint name="joint0" type="hinge" pos="0 0 0" axis="0 0 1" limited="false"/>
      <geom name="link0" type="capsule" fromto="0 0 0 0.1 0 0" size="0.01" rgba="0 0.4 0.6 1"/>
      <body name="body1" pos="0.1 0 0">
        <joint name="joint1" type="hinge" pos="0 0 0" axis="0 0 1" limited="true" range="-3.0 3.0"/>
        <geom name="link1" type="capsule" fromto="0 0 0 0.1 0 0" size="0.01" rgba="0 0.4 0.6 1"/>
        <body name="fingertip" pos="0.11 0 0">
          <geom name="fingertip" type="sphere" pos="0 0 0" size="0.01" contype="0" rgba="0 0.8 0.6 1"/>
        </body>
      </body>
    </body>

    <!-- The slide refs equal the body offset, so qpos of target_x/target_y is the
         target's world x/y. -->
    <body name="target" pos="0.1 -0.1 0.01">
      <joint name="target_x" type="slide" pos="0 0 0" axis="1 0 0" limited="true" range="-0.27 0.27" ref="0.1"
             armature="0" damping="0" stiffness="0"/>
      <joint name="target_y" type="slide" pos="0 0 0" axis="0 1 0" limited="true" range="-0.27 0.27" ref="-0.1"
             armature="0" damping="0" stiffness="0"/>
      <geom name="target" type="sphere" pos="0 0 0" size="0.009" contype="0" conaffinity="0" rgba="0.9 0.2 0.2 1"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="joint0" joint="joint0" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="joint1" joint="joint1" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
