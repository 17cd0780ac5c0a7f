<!-- Half-height Lack leg: 0.200 x 0.050 x 0.050 m, frame at one corner. -->
<KinBody name="short_leg">
  <Body name="short_leg" type="dynamic">
    <Geom type="box">
      <extents>0.100 0.025 0.025</extents>
      <translation>0.100 0.025 0.025</translation>
    </Geom>
  </Body>
</KinBody>
