<scene version="3.0.0">
<shape type="rectangle">
<bsdf type="roughconductor">
<float name="alpha" value="-1"/>
</bsdf>
</shape>
</scene>
