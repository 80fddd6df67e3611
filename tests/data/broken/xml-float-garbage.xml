<scene version="3.0.0">
<shape type="rectangle">
<bsdf type="roughconductor">
<float name="alpha" value="0.1x"/>
</bsdf>
</shape>
</scene>
