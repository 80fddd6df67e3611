<scene version="3.0.0">
<sensor type="perspective">
<film type="hdrfilm">
<integer name="width" value="60000"/>
<integer name="height" value="60000"/>
</film>
</sensor>
<shape type="rectangle"><bsdf type="diffuse"/></shape>
</scene>
