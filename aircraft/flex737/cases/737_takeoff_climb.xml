<?xml version="1.0" encoding="utf-8"?>
<runscript name="737 take-off, climb and acceleration (aeroelastic-jsbsim envelope run)">
  <description>
    JSBSim's stock 737 from the runway (reset00): ground trim, full thrust, rotation at
    150 KCAS into a 10 deg pitch-attitude climb (a proportional pitch-attitude and rate hold
    on the elevator command), gear up above 400 ft, then at 9000 ft a 2.5 deg pitch attitude
    to accelerate towards cruise speed. No stock 737 script takes off and climbs (737_cruise
    and the steady-turn scripts start at cruise; B737_Runway and b737_runway_new stay on the
    ground), so this one was written for the ROM schedule's envelope run (docs/realtime.md):
    python -m aeroelastic_jsbsim run aircraft/flex737/cases/737_takeoff_climb.xml -o climb.csv
  </description>
  <use aircraft="737" initialize="reset00"/>
  <run start="0.0" end="300" dt="0.00833333">
    <property value="0"> ap/rotate </property>
    <property value="0.1745"> ap/theta-cmd-rad </property>

    <event name="Engines running">
      <condition> simulation/sim-time-sec ge 0.0 </condition>
      <set name="propulsion/engine[0]/set-running" value="1"/>
      <set name="propulsion/engine[1]/set-running" value="1"/>
    </event>

    <event name="On-ground trim">
      <condition> simulation/sim-time-sec ge 0.25 </condition>
      <set name="simulation/do_simple_trim" value="2"/>
    </event>

    <event name="Full thrust">
      <condition> simulation/sim-time-sec ge 1.0 </condition>
      <set name="fcs/throttle-cmd-norm[0]" value="1.0"/>
      <set name="fcs/throttle-cmd-norm[1]" value="1.0"/>
      <notify/>
    </event>

    <event name="Rotate">
      <condition> velocities/vc-kts ge 150.0 </condition>
      <set name="ap/rotate" value="1"/>
      <notify>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <event name="Pitch-attitude hold" continuous="true">
      <condition> ap/rotate ge 1 </condition>
      <set name="fcs/elevator-cmd-norm">
        <function>
          <sum>
            <value> -0.1 </value>
            <product>
              <value> 2.0 </value>
              <difference>
                <property> attitude/theta-rad </property>
                <property> ap/theta-cmd-rad </property>
              </difference>
            </product>
            <product>
              <value> 1.5 </value>
              <property> velocities/q-rad_sec </property>
            </product>
          </sum>
        </function>
      </set>
    </event>

    <event name="Gear up">
      <condition> position/h-agl-ft ge 400.0 </condition>
      <set name="gear/gear-cmd-norm" value="0"/>
      <notify>
        <property>velocities/vc-kts</property>
      </notify>
    </event>

    <event name="Level off to accelerate">
      <condition> position/h-sl-ft ge 9000.0 </condition>
      <set name="ap/theta-cmd-rad" value="0.0436" action="FG_RAMP" tc="10.0"/>
      <notify>
        <property>velocities/vc-kts</property>
        <property>velocities/mach</property>
      </notify>
    </event>
  </run>
</runscript>
