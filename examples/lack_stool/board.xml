<!-- Half-height Lack table top: 0.551 x 0.551 x 0.050 m, frame at one corner. -->
<KinBody name="board">
  <Body name="board" type="dynamic">
    <Geom type="box">
      <extents>0.2755 0.2755 0.025</extents>
      <translation>0.2755 0.2755 0.025</translation>
    </Geom>
  </Body>
</KinBody>
