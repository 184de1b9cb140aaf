<?xml version='1.0' encoding='utf-8'?>
<logs xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
  <log uid="L">
    <logCurveInfo uid="TIME"><mnemonic>TIME</mnemonic></logCurveInfo>
    <logCurveInfo uid="SRPM"><mnemonic>SRPM</mnemonic><unit>rpm</unit></logCurveInfo>
    <logCurveInfo uid="STOR"><mnemonic>STOR</mnemonic><unit>kN.m</unit></logCurveInfo>
    <logCurveInfo uid="ROPA"><mnemonic>ROPA</mnemonic><unit>m/h</unit></logCurveInfo>
    <logData>
      <mnemonicList>TIME,SRPM,STOR,ROPA</mnemonicList>
      <unitList>,rpm,kN.m,m/h</unitList>
      <data>2025-03-14T08:00:00.000Z,60,5.25,10</data>
      <data>2025-03-14T08:00:00.010Z,61,6.25,10</data>
      <data>2025-03-14T08:00:00.020Z,NULL,7.25,10</data>
      <data>2025-03-14T08:00:00.030Z,63,5.25,10</data>
      <data>2025-03-14T08:00:00.040Z,64,6.25,10</data>
      <data>2025-03-14T08:00:00.050Z,65,7.25,10</data>
    </logData>
  </log>
</logs>
