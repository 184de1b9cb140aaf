<?xml version='1.0' encoding='utf-8'?>
<logs xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
  <log uidWell="W-1750" uidWellbore="WB-1" uid="L-TIME-10HZ">
    <nameWell>drillcpp example</nameWell>
    <nameWellbore>main</nameWellbore>
    <name>surface 10 Hz</name>
    <indexType>date time</indexType>
    <startDateTimeIndex>2025-03-14T08:00:00.100Z</startDateTimeIndex>
    <endDateTimeIndex>2025-03-14T08:01:30.000Z</endDateTimeIndex>
    <direction>increasing</direction>
    <indexCurve>TIME</indexCurve>
    <nullValue>-999.25</nullValue>
    <logCurveInfo uid="TIME">
      <mnemonic>TIME</mnemonic>
      <typeLogData>date time</typeLogData>
    </logCurveInfo>
    <logCurveInfo uid="SRPM">
      <mnemonic>SRPM</mnemonic>
      <unit>rpm</unit>
      <typeLogData>double</typeLogData>
    </logCurveInfo>
    <logCurveInfo uid="STOR">
      <mnemonic>STOR</mnemonic>
      <unit>kN.m</unit>
      <typeLogData>double</typeLogData>
    </logCurveInfo>
    <logCurveInfo uid="ROPA">
      <mnemonic>ROPA</mnemonic>
      <unit>ft/h</unit>
      <typeLogData>double</typeLogData>
    </logCurveInfo>
    <logCurveInfo uid="SWOB">
      <mnemonic>SWOB</mnemonic>
      <unit>kN</unit>
      <typeLogData>double</typeLogData>
    </logCurveInfo>
    <logCurveInfo uid="DBTM">
      <mnemonic>DBTM</mnemonic>
      <unit>m</unit>
      <typeLogData>double</typeLogData>
    </logCurveInfo>
    <logCurveInfo uid="DMEA">
      <mnemonic>DMEA</mnemonic>
      <unit>m</unit>
      <typeLogData>double</typeLogData>
    </logCurveInfo>
    <logData>
      <mnemonicList>TIME,SRPM,STOR,ROPA,SWOB,DBTM,DMEA</mnemonicList>
      <unitList>,rpm,kN.m,m/h,kN,m,m</unitList>
      <data>2025-03-14T08:00:00.100Z,0.02,0.0006779089741657001,0.0,0.0,1750.0000559999999,1750.0091999999997</data>
      <data>2025-03-14T08:00:00.200Z,0.14,0.004338617434660481,0.0,0.0,1750.0000559999999,1750.0091999999997</data>
      <data>2025-03-14T08:00:00.300Z,0.37,0.01179561615048318,0.0,0.0,1750.0000559999999,1750.0091999999997</data>
      <data>2025-03-14T08:00:00.400Z,0.71,0.025353795633797187,0.0,0.0,1750.0000559999999,1750.0091999999997</data>
      <data>2025-03-14T08:00:00.500Z,1.16,0.049216191524429825,0.0,0.0,1750.0000559999999,1750.0091999999997</data>
      <data>2025-03-14T08:00:00.600Z,1.68,0.08284047664304856,0.0,0.0,1750.0000559999999,1750.0091999999997</data>
    </logData>
  </log>
</logs>