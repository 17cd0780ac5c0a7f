<!-- IKEA Lack table leg: 0.400 x 0.050 x 0.050 m, part frame at one corner. -->
<KinBody name="leg">
  <Body name="leg" type="dynamic">
    <Geom type="box">
      <extents>0.200 0.025 0.025</extents>
      <translation>0.200 0.025 0.025</translation>
    </Geom>
  </Body>
</KinBody>
