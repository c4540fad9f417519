<?xml version="1.0"?>
<!--
  drop-sim maneuver: full-stick 360 deg roll, the fastest roll this model flies honestly.

  Standard JSBSim script (see turn_3g.xml). Timeline: trim straight and level at Mach 0.8,
  5 000 m; autopilot engaged in load-factor mode (Nz = 1 g, stick neutral), wings level,
  sideslip and Mach hold; at 2 s the roll-rate mode commands more than the F-16 roll law can
  give, i.e. full right stick; after 340 deg of roll the bank hold (roll rate limited to
  3 rad/s) stops it wings level. dropsim/stated-roll-rate-rad_sec is the peak roll rate this
  model reaches (measured with jsbsim 1.3.3; an idealised 2 pi rad/s roll is beyond any
  shipped JSBSim model and is left to the idealised profiles). The AMB failure defaults to
  3 s, during the steady part of the roll.
-->
<runscript name="drop-sim 360 deg roll">
  <use aircraft="f16" initialize="dropsim_m08_h5000m"/>
  <run start="0.0" end="8.0" dt="0.008333333333333333">
    <property value="3.0"> dropsim/fail-time-s </property>
    <property value="2.55"> dropsim/stated-roll-rate-rad_sec </property>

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

    <event name="full right stick">
      <condition> simulation/sim-time-sec ge 2.0 </condition>
      <set name="dropsim/ap/p-cmd-rad_sec" value="10.0"/>
      <set name="dropsim/ap/roll-mode" value="1"/>
    </event>

    <event name="stop the roll wings level">
      <condition> dropsim/ap/roll-angle-rad ge 5.934 </condition>
      <set name="dropsim/ap/p-limit-rad_sec" value="3.0"/>
      <set name="dropsim/ap/phi-cmd-rad" value="0"/>
      <set name="dropsim/ap/roll-mode" value="0"/>
    </event>
  </run>
</runscript>
