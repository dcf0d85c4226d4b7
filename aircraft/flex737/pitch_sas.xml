<?xml version="1.0"?>
<!-- Pitch-rate stability augmentation of flex737 (docs/ase.md): the forward-fuselage pitch-rate
     gyro (aeroelastic/sensors/fwd_pitch_gyro, rad/s, nose-up positive), a gain of 2.5
     (normalised elevator command per rad/s: positive, trailing edge down for nose-up rate;
     chosen so that the first fuselage vertical bending mode, not the rigid body, limits the
     margins: docs/ase.md) and a 20 rad/s
     actuator lag. Its output is summed into the 737's "Pitch Trim Sum" (aircraft TOML,
     [loops.pitch_sas]). No notch: see pitch_sas_notch.xml. -->
<system name="pitch_sas">
  <channel name="Pitch SAS">
    <pure_gain name="Pitch SAS Gain">
      <input>aeroelastic/sensors/fwd_pitch_gyro</input>
      <gain>2.5</gain>
    </pure_gain>
    <actuator name="Pitch SAS Actuator">
      <input>fcs/pitch-sas-gain</input>
      <lag>20.0</lag>
      <clipto><min>-0.5</min><max>0.5</max></clipto>
    </actuator>
  </channel>
</system>
