<scene version="3.0.0">
<shape type="obj">
<string name="filename" value="no-such-mesh.obj"/>
</shape>
</scene>
