<!-- Bench seat plank: 1.20 x 0.35 x 0.04 m, frame at one corner. -->
<KinBody name="top">
  <Body name="top" type="dynamic">
    <Geom type="box">
      <extents>0.60 0.175 0.02</extents>
      <translation>0.60 0.175 0.02</translation>
    </Geom>
  </Body>
</KinBody>
