<?xml version="1.0"?>
<!--
  drop-sim initial condition: straight and level at Mach 0.8, 5 000 m, heading north.
  (JSBSim initialisation file; dropsim.flight copies it next to the F-16 it builds.)
  Latitude, longitude and altitude come before the Mach number, which JSBSim converts with
  the atmosphere at that altitude. The engine is started by the scripts
  (propulsion/set-running = -1) before they trim.
-->
<initialize name="dropsim_m08_h5000m">
  <latitude unit="DEG"> 47.0 </latitude>
  <longitude unit="DEG"> 8.0 </longitude>
  <altitude unit="M"> 5000.0 </altitude>
  <mach> 0.8 </mach>
  <gamma unit="DEG"> 0.0 </gamma>
  <phi unit="DEG"> 0.0 </phi>
  <psi unit="DEG"> 0.0 </psi>
  <beta unit="DEG"> 0.0 </beta>
</initialize>
