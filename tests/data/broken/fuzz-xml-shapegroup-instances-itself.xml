<scene><shape type="shapegroup" id="g"><shape type="cube"/><shape type="instance"><ref id="g"/></shape></shape></scene>
