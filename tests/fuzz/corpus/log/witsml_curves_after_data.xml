<?xml version='1.0' encoding='utf-8'?>
<logs xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
  <log uid="L">
    <logCurveInfo uid="TIME"><mnemonic>TIME</mnemonic><unit>s</unit></logCurveInfo>
    <logCurveInfo uid="SRPM"><mnemonic>SRPM</mnemonic><unit>rpm</unit></logCurveInfo>
    <logCurveInfo uid="STOR"><mnemonic>STOR</mnemonic><unit>kN.m</unit></logCurveInfo>
    <logCurveInfo uid="ROPA"><mnemonic>ROPA</mnemonic><unit>m/h</unit></logCurveInfo>
    <logData>
      <unitList>,rpm,kN.m,m/h</unitList>
      <data>0.00,60,5.25,10</data>
      <data>0.01,61,6.25,10</data>
      <data>0.02,62,7.25,10</data>
      <data>0.03,63,5.25,10</data>
      <data>0.04,64,6.25,10</data>
    <mnemonicList>TIME,STOR,SRPM,ROPA</mnemonicList></logData>
  </log>
</logs>
