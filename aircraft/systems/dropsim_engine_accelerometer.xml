<?xml version="1.0"?>
<!--
  drop-sim: a JSBSim accelerometer at the engine reference point O_B.

  It is an independent check of the specific force dropsim.flight computes at O_B from the CG
  values (f_O = f_CG + w_dot x r + w x (w x r)). It reads body axes (X forward, Y right,
  Z down) in ft/s^2 and, like every JSBSim sensor, is one frame stale after run(): the FCS and
  the systems run before the equations of motion. The location below is the shipped default
  (aircraft/f16_engine.toml, [engine_reference_point]); dropsim.flight.build_model_root writes
  the location of the installation in use into its copy.
-->
<system name="dropsim-engine-accelerometer">

  <channel name="dropsim engine-point accelerometer">

    <accelerometer name="dropsim/engine-accel/x-fps2">
      <location unit="IN">
        <x> -100.0 </x>
        <y> 0.0 </y>
        <z> 0.0 </z>
      </location>
      <orientation unit="DEG">
        <roll> 0.0 </roll>
        <pitch> 0.0 </pitch>
        <yaw> 0.0 </yaw>
      </orientation>
      <axis> X </axis>
    </accelerometer>

    <accelerometer name="dropsim/engine-accel/y-fps2">
      <location unit="IN">
        <x> -100.0 </x>
        <y> 0.0 </y>
        <z> 0.0 </z>
      </location>
      <orientation unit="DEG">
        <roll> 0.0 </roll>
        <pitch> 0.0 </pitch>
        <yaw> 0.0 </yaw>
      </orientation>
      <axis> Y </axis>
    </accelerometer>

    <accelerometer name="dropsim/engine-accel/z-fps2">
      <location unit="IN">
        <x> -100.0 </x>
        <y> 0.0 </y>
        <z> 0.0 </z>
      </location>
      <orientation unit="DEG">
        <roll> 0.0 </roll>
        <pitch> 0.0 </pitch>
        <yaw> 0.0 </yaw>
      </orientation>
      <axis> Z </axis>
    </accelerometer>

  </channel>

</system>
