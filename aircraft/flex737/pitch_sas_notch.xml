<?xml version="1.0"?>
<!-- Pitch-rate stability augmentation of flex737 with a structural notch (docs/ase.md): the
     system of pitch_sas.xml (forward-fuselage pitch-rate gyro, gain 2.5 normalised elevator
     command per rad/s, 20 rad/s actuator lag) with a notch at the first symmetric fuselage
     vertical bending mode as it appears in the loop at 20000 ft, 280 KCAS (5.34 Hz, 33.5 rad/s):
     JSBSim's second_order_filter (s^2 + 2 zz w s + w^2) / (s^2 + 2 zp w s + w^2), zz = 0.05,
     zp = 0.5 (depth zz/zp = -20 dB), w = 33.7 rad/s pre-warped for JSBSim's Tustin form at
     120 Hz (its digital notch then sits at 33.5 rad/s). -->
<system name="pitch_sas_notch">
  <channel name="Pitch SAS">
    <pure_gain name="Pitch SAS Gain">
      <input>aeroelastic/sensors/fwd_pitch_gyro</input>
      <gain>2.5</gain>
    </pure_gain>
    <second_order_filter name="Pitch SAS Notch">
      <input>fcs/pitch-sas-gain</input>
      <c1>1.0</c1>
      <c2>3.37</c2>
      <c3>1135.69</c3>
      <c4>1.0</c4>
      <c5>33.7</c5>
      <c6>1135.69</c6>
    </second_order_filter>
    <actuator name="Pitch SAS Actuator">
      <input>fcs/pitch-sas-notch</input>
      <lag>20.0</lag>
      <clipto><min>-0.5</min><max>0.5</max></clipto>
    </actuator>
  </channel>
</system>
