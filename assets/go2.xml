<!--
  Unitree Go2 quadruped, written for this project from the physical facts in
  shared/reference/go2_facts.md (masses, inertias, kinematics and limits as in the MuJoCo
  Menagerie description). Primitive geometry only, no meshes. Robot only: no floor, no light
  (pipeline/robot.py::flat_ground_spec adds them).

  Units: metres, kilograms, kg*m^2, radians, newton-metres.

  Every inertial element gives its principal moments (diaginertia) with the quaternion of the
  principal axes in the body frame (quat, w x y z), as the facts list them: without the quat the
  moments would lie along the body's own axes (for the base: roll and yaw swapped).

  Choices that differ from Menagerie, for simulation speed in RL:
    * pyramidal friction cone, impratio 1, timestep 5 ms, few solver iterations;
    * one geom set for collision and display (collision geoms carry rgba);
    * robot geoms have contype=1 conaffinity=0: no self-collision, they collide only with
      geoms that have conaffinity=1 (the terrain, contype=0 conaffinity=1);
    * feet use condim 3 (sliding friction only, about 15% faster than condim 6 while
      standing); the torsional/rolling coefficients of Menagerie are kept in the friction
      attribute but are inactive with condim 3;
    * solver iterations 6, ls_iterations 8: the Newton solver needs 1 iteration while standing
      and about 2.5 on average (99th percentile 6) in random-action tumbling tests, so the cap
      rarely binds. Joint frictionloss 0.2 as in Menagerie (it costs about 10% of step time).
  Actuators are direct-torque motors (gear 1); pipeline/robot.py::set_pd_actuators turns
  them into PD position servos on a compiled model.
-->
<mujoco model="go2">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.005" integrator="implicitfast" cone="pyramidal" impratio="1"
          iterations="6" ls_iterations="8"/>

  <default>
    <default class="go2">
      <!-- joint friction: damping N*m*s/rad, armature kg*m^2, frictionloss N*m -->
      <joint damping="2" armature="0.01" frictionloss="0.2"/>
      <geom contype="1" conaffinity="0" condim="3" friction="0.6"/>
      <motor ctrllimited="true" forcelimited="true"/>
      <site group="5" rgba="1 0 0 0.3"/>

      <!-- hip abduction: joint about x, hip cylinder along y -->
      <default class="hip">
        <joint axis="1 0 0" range="-1.0472 1.0472"/>
        <motor ctrlrange="-23.7 23.7" forcerange="-23.7 23.7"/>
        <geom type="cylinder" size="0.046 0.02" zaxis="0 1 0" rgba="0.55 0.55 0.58 1"/>
      </default>
      <!-- thigh (hip flexion): joint about y, box hanging down -->
      <default class="thigh">
        <joint axis="0 1 0"/>
        <motor ctrlrange="-23.7 23.7" forcerange="-23.7 23.7"/>
        <geom type="box" size="0.017 0.01225 0.1065" pos="0 0 -0.1065" rgba="0.78 0.78 0.8 1"/>
        <default class="front_thigh">
          <joint range="-1.5708 3.4907"/>
        </default>
        <default class="rear_thigh">
          <joint range="-0.5236 4.5379"/>
        </default>
      </default>
      <!-- calf (knee): joint about y, two cylinders and the foot sphere -->
      <default class="calf">
        <joint axis="0 1 0" range="-2.7227 -0.83776"/>
        <motor ctrlrange="-45.43 45.43" forcerange="-45.43 45.43"/>
        <default class="calf_upper">
          <geom type="cylinder" size="0.013" fromto="-0.004 0 -0.001 0.020 0 -0.119"
                rgba="0.15 0.15 0.16 1"/>
        </default>
        <default class="calf_lower">
          <geom type="cylinder" size="0.011" fromto="0.0216 0 -0.1155 0.0184 0 -0.1805"
                rgba="0.15 0.15 0.16 1"/>
        </default>
        <default class="foot">
          <geom type="sphere" size="0.022" pos="-0.002 0 -0.213" friction="0.8 0.02 0.01"
                rgba="0.05 0.05 0.05 1"/>
        </default>
        <!-- touch-sensor volume: slightly larger than the foot sphere, same centre -->
        <default class="foot_site">
          <site type="sphere" size="0.025" pos="-0.002 0 -0.213"/>
        </default>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0.445" childclass="go2">
      <inertial pos="0.021112 0 -0.005366" mass="6.921"
                diaginertia="0.107027 0.0980771 0.0244531"
                quat="-0.000543471 0.713435 -0.00173769 0.700719"/>
      <freejoint name="root"/>
      <geom name="base_box" type="box" size="0.1881 0.04675 0.057" rgba="0.22 0.22 0.24 1"/>
      <geom name="head" type="cylinder" size="0.05 0.045" pos="0.285 0 0.01"
            rgba="0.3 0.3 0.33 1"/>
      <geom name="head_bottom" type="sphere" size="0.047" pos="0.293 0 -0.06"
            rgba="0.3 0.3 0.33 1"/>
      <site name="imu" pos="-0.02557 0 0.04232"/>

      <!-- ===== FL leg (front left) ===== -->
      <body name="FL_hip" pos="0.1934 0.0465 0">
        <inertial pos="-0.0054 0.00194 -0.000105" mass="0.678"
                  diaginertia="0.00088403 0.000596003 0.000479967"
                  quat="0.497014 0.499245 0.505462 0.498237"/>
        <joint name="FL_hip_joint" class="hip"/>
        <geom name="FL_hip_geom" class="hip" pos="0 0.08 0"/>
        <body name="FL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" mass="1.152"
                    diaginertia="0.00594973 0.00584149 0.000878787"
                    quat="0.829533 0.0847635 -0.0200632 0.551623"/>
          <joint name="FL_thigh_joint" class="front_thigh"/>
          <geom name="FL_thigh_geom" class="thigh"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 -0.000622121 -0.141417" mass="0.241352"
                      diaginertia="0.0014901 0.00146356 5.31397e-05"
                      quat="0.710672 0.00154099 -0.00450087 0.703508"/>
            <joint name="FL_calf_joint" class="calf"/>
            <geom name="FL_calf_geom" class="calf_upper"/>
            <geom name="FL_calf_lower_geom" class="calf_lower"/>
            <geom name="FL_foot" class="foot"/>
            <site name="FL_foot_site" class="foot_site"/>
          </body>
        </body>
      </body>
      <!-- ===== FR leg (front right) ===== -->
      <body name="FR_hip" pos="0.1934 -0.0465 0">
        <inertial pos="-0.0054 -0.00194 -0.000105" mass="0.678"
                  diaginertia="0.00088403 0.000596003 0.000479967"
                  quat="0.498237 0.505462 0.499245 0.497014"/>
        <joint name="FR_hip_joint" class="hip"/>
        <geom name="FR_hip_geom" class="hip" pos="0 -0.08 0"/>
        <body name="FR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" mass="1.152"
                    diaginertia="0.00594973 0.00584149 0.000878787"
                    quat="0.551623 -0.0200632 0.0847635 0.829533"/>
          <joint name="FR_thigh_joint" class="front_thigh"/>
          <geom name="FR_thigh_geom" class="thigh"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 0.000622121 -0.141417" mass="0.241352"
                      diaginertia="0.0014901 0.00146356 5.31397e-05"
                      quat="0.703508 -0.00450087 0.00154099 0.710672"/>
            <joint name="FR_calf_joint" class="calf"/>
            <geom name="FR_calf_geom" class="calf_upper"/>
            <geom name="FR_calf_lower_geom" class="calf_lower"/>
            <geom name="FR_foot" class="foot"/>
            <site name="FR_foot_site" class="foot_site"/>
          </body>
        </body>
      </body>
      <!-- ===== RL leg (rear left) ===== -->
      <body name="RL_hip" pos="-0.1934 0.0465 0">
        <inertial pos="0.0054 0.00194 -0.000105" mass="0.678"
                  diaginertia="0.00088403 0.000596003 0.000479967"
                  quat="0.505462 0.498237 0.497014 0.499245"/>
        <joint name="RL_hip_joint" class="hip"/>
        <geom name="RL_hip_geom" class="hip" pos="0 0.08 0"/>
        <body name="RL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" mass="1.152"
                    diaginertia="0.00594973 0.00584149 0.000878787"
                    quat="0.829533 0.0847635 -0.0200632 0.551623"/>
          <joint name="RL_thigh_joint" class="rear_thigh"/>
          <geom name="RL_thigh_geom" class="thigh"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 -0.000622121 -0.141417" mass="0.241352"
                      diaginertia="0.0014901 0.00146356 5.31397e-05"
                      quat="0.710672 0.00154099 -0.00450087 0.703508"/>
            <joint name="RL_calf_joint" class="calf"/>
            <geom name="RL_calf_geom" class="calf_upper"/>
            <geom name="RL_calf_lower_geom" class="calf_lower"/>
            <geom name="RL_foot" class="foot"/>
            <site name="RL_foot_site" class="foot_site"/>
          </body>
        </body>
      </body>
      <!-- ===== RR leg (rear right) ===== -->
      <body name="RR_hip" pos="-0.1934 -0.0465 0">
        <inertial pos="0.0054 -0.00194 -0.000105" mass="0.678"
                  diaginertia="0.00088403 0.000596003 0.000479967"
                  quat="0.499245 0.497014 0.498237 0.505462"/>
        <joint name="RR_hip_joint" class="hip"/>
        <geom name="RR_hip_geom" class="hip" pos="0 -0.08 0"/>
        <body name="RR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" mass="1.152"
                    diaginertia="0.00594973 0.00584149 0.000878787"
                    quat="0.551623 -0.0200632 0.0847635 0.829533"/>
          <joint name="RR_thigh_joint" class="rear_thigh"/>
          <geom name="RR_thigh_geom" class="thigh"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 0.000622121 -0.141417" mass="0.241352"
                      diaginertia="0.0014901 0.00146356 5.31397e-05"
                      quat="0.703508 -0.00450087 0.00154099 0.710672"/>
            <joint name="RR_calf_joint" class="calf"/>
            <geom name="RR_calf_geom" class="calf_upper"/>
            <geom name="RR_calf_lower_geom" class="calf_lower"/>
            <geom name="RR_foot" class="foot"/>
            <site name="RR_foot_site" class="foot_site"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Direct torque motors, Menagerie order (right before left, front before rear). -->
  <actuator>
    <motor name="FR_hip" joint="FR_hip_joint" class="hip"/>
    <motor name="FR_thigh" joint="FR_thigh_joint" class="thigh"/>
    <motor name="FR_calf" joint="FR_calf_joint" class="calf"/>
    <motor name="FL_hip" joint="FL_hip_joint" class="hip"/>
    <motor name="FL_thigh" joint="FL_thigh_joint" class="thigh"/>
    <motor name="FL_calf" joint="FL_calf_joint" class="calf"/>
    <motor name="RR_hip" joint="RR_hip_joint" class="hip"/>
    <motor name="RR_thigh" joint="RR_thigh_joint" class="thigh"/>
    <motor name="RR_calf" joint="RR_calf_joint" class="calf"/>
    <motor name="RL_hip" joint="RL_hip_joint" class="hip"/>
    <motor name="RL_thigh" joint="RL_thigh_joint" class="thigh"/>
    <motor name="RL_calf" joint="RL_calf_joint" class="calf"/>
  </actuator>

  <sensor>
    <!-- IMU on the base: orientation (world->site quaternion), angular velocity rad/s,
         linear acceleration m/s^2 (includes gravity), linear velocity m/s; all in the site frame -->
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_acc" site="imu"/>
    <velocimeter name="imu_linvel" site="imu"/>
    <!-- feet: normal contact force inside the foot site (N), foot centre in world frame (m) -->
    <touch name="FL_foot_touch" site="FL_foot_site"/>
    <touch name="FR_foot_touch" site="FR_foot_site"/>
    <touch name="RL_foot_touch" site="RL_foot_site"/>
    <touch name="RR_foot_touch" site="RR_foot_site"/>
    <framepos name="FL_foot_pos" objtype="site" objname="FL_foot_site"/>
    <framepos name="FR_foot_pos" objtype="site" objname="FR_foot_site"/>
    <framepos name="RL_foot_pos" objtype="site" objname="RL_foot_site"/>
    <framepos name="RR_foot_pos" objtype="site" objname="RR_foot_site"/>
  </sensor>

  <keyframe>
    <!-- base at 0.27 m, upright; every leg hip 0, thigh 0.9, calf -1.8 (leg order FL FR RL RR) -->
    <key name="home"
         qpos="0 0 0.27 1 0 0 0
               0 0.9 -1.8  0 0.9 -1.8  0 0.9 -1.8  0 0.9 -1.8"/>
  </keyframe>
</mujoco>
