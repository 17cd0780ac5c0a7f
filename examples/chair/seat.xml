<!-- Chair seat: 0.45 x 0.45 x 0.03 m board, frame at one corner. -->
<KinBody name="seat">
  <Body name="seat" type="dynamic">
    <Geom type="box">
      <extents>0.225 0.225 0.015</extents>
      <translation>0.225 0.225 0.015</translation>
    </Geom>
  </Body>
</KinBody>
