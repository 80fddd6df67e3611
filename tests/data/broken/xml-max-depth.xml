<scene version="3.0.0">
<integrator type="path">
<integer name="max_depth" value="-7"/>
</integrator>
<shape type="rectangle"><bsdf type="diffuse"/></shape>
</scene>
