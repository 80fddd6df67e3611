<scene version="3.0.0">
<shape type="rectangle">
<bsdf type="diffuse">
<float name="reflectance" value="$albedo"/>
</bsdf>
</shape>
</scene>
