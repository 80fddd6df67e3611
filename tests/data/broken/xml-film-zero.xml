<scene version="3.0.0">
<sensor type="perspective">
<film type="hdrfilm">
<integer name="width" value="0"/>
</film>
</sensor>
<shape type="rectangle"><bsdf type="diffuse"/></shape>
</scene>
