<?xml version="1.0"?>
<!--
  drop-sim maneuver: push-over to Nz = 0 g (onset 2 g/s) held 3 s, then back to 1 g.

  Standard JSBSim script (see turn_3g.xml). Timeline: trim straight and level at Mach 0.8,
  5 000 m; autopilot engaged in load-factor mode (Nz = 1), wings level, sideslip and Mach
  hold; at 2 s the Nz command ramps from 1 to 0 g in 0.5 s; hold until 6 s, the flight path
  bending down into a dive; ramp back to 1 g in 1 s. The AMB failure defaults to 4.5 s,
  inside the hold.
-->
<runscript name="drop-sim push-over to 0 g">
  <use aircraft="f16" initialize="dropsim_m08_h5000m"/>
  <run start="0.0" end="10.0" dt="0.008333333333333333">
    <property value="4.5"> dropsim/fail-time-s </property>
    <property value="3.5"> dropsim/hold-start-s </property>
    <property value="6.0"> dropsim/hold-end-s </property>
    <property value="0"> dropsim/hold-nz </property>

    <event name="start engine, gear up, trim">
      <description> After run_ic the engine is off and the gear is down. </description>
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="propulsion/set-running" value="-1"/>
      <set name="gear/gear-cmd-norm" value="0"/>
      <set name="gear/gear-pos-norm" value="0"/>
      <set name="simulation/do_simple_trim" value="1"/>
    </event>

    <event name="engage autopilot, load-factor mode">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="dropsim/ap/pitch-mode" value="0"/>
      <set name="dropsim/ap/nz-cmd" value="1"/>
      <set name="dropsim/ap/roll-mode" value="0"/>
      <set name="dropsim/ap/phi-cmd-rad" value="0"/>
      <set name="dropsim/ap/mach-hold" value="1"/>
      <set name="dropsim/ap/engage" value="1"/>
    </event>

    <event name="push over to 0 g">
      <condition> simulation/sim-time-sec ge 2.0 </condition>
      <set name="dropsim/ap/nz-cmd" value="0" action="FG_RAMP" tc="0.5"/>
    </event>

    <event name="back to 1 g">
      <condition> simulation/sim-time-sec ge 6.0 </condition>
      <set name="dropsim/ap/nz-cmd" value="1" action="FG_RAMP" tc="1.0"/>
    </event>
  </run>
</runscript>
