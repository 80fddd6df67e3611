<scene version="3.0.0">
<shape type="rectangle">
<emitter type="area">
<rgb name="radiance" value="-5"/>
</emitter>
</shape>
</scene>
