<scene version="3.0.0">
<shape type="rectangle">
<ref id="no-such-bsdf"/>
</shape>
</scene>
