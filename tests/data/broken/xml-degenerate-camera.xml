<scene version="3.0.0">
<sensor type="perspective">
<transform name="to_world">
<matrix value="0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 1"/>
</transform>
</sensor>
<shape type="rectangle"><bsdf type="diffuse"/></shape>
</scene>
