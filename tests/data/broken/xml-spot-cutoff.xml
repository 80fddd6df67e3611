<scene version="3.0.0">
<emitter type="spot">
<float name="cutoff_angle" value="-5"/>
</emitter>
<shape type="rectangle"><bsdf type="diffuse"/></shape>
</scene>
