<?xml version="1.0"?>
<!--
  FlightGear generic protocol for washout: one line per frame,
  elapsed time (s), pilot specific force x, y, z (ft/s², body axes), body rates p, q, r (rad/s).
  Copy to $FG_ROOT/Protocol/washout.xml and start FlightGear with
    fgfs --generic=socket,out,60,127.0.0.1,5600,udp,washout
  then run: washout live --source flightgear-generic
-->
<PropertyList>
  <generic>
    <output>
      <line_separator>newline</line_separator>
      <var_separator>,</var_separator>
      <chunk>
        <name>elapsed time (s)</name>
        <type>double</type>
        <format>%.6f</format>
        <node>/sim/time/elapsed-sec</node>
      </chunk>
      <chunk>
        <name>pilot specific force x (ft/s^2)</name>
        <type>float</type>
        <format>%.6f</format>
        <node>/accelerations/pilot/x-accel-fps_sec</node>
      </chunk>
      <chunk>
        <name>pilot specific force y (ft/s^2)</name>
        <type>float</type>
        <format>%.6f</format>
        <node>/accelerations/pilot/y-accel-fps_sec</node>
      </chunk>
      <chunk>
        <name>pilot specific force z (ft/s^2)</name>
        <type>float</type>
        <format>%.6f</format>
        <node>/accelerations/pilot/z-accel-fps_sec</node>
      </chunk>
      <chunk>
        <name>roll rate p (rad/s)</name>
        <type>float</type>
        <format>%.6f</format>
        <node>/orientation/p-body</node>
      </chunk>
      <chunk>
        <name>pitch rate q (rad/s)</name>
        <type>float</type>
        <format>%.6f</format>
        <node>/orientation/q-body</node>
      </chunk>
      <chunk>
        <name>yaw rate r (rad/s)</name>
        <type>float</type>
        <format>%.6f</format>
        <node>/orientation/r-body</node>
      </chunk>
    </output>
  </generic>
</PropertyList>
