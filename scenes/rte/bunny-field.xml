<?xml version="1.0" encoding="utf-8"?>
<!--
  Bunny field: 25 instances of the Stanford bunny (69451 triangles; shared/scenes/stanford-bunny) in a room,
  the two-level scene of scripts/rte-tables (issue 12 item 2, thesis line 2452). One shapegroup holds the
  bunny; each <instance> rotates it about y, scales it (one mirrored: a negative x scale) and places it on
  the floor (the OBJ's lowest vertex is at y = 0.4948). The floor and walls are one rectangle mesh placed
  four times (instances too, of a two-triangle bottom tree); the pedestal cube is placed once (world
  triangles of the top tree). Flattened: 1.74 M triangles. `raylab rte` builds the two-level hierarchy by
  default (instances auto), or one tree over the flattened scene (instances flatten).
  Generated once by hand-run Python (grid 5 x 5, spacing 3.2, seeded angles and scales).
-->
<scene version="3.0.0">
	<default name="resx" value="192"/>
	<default name="resy" value="192"/>

	<sensor type="perspective">
		<float name="fov" value="60"/>
		<transform name="to_world">
			<lookat origin="0, 7.5, 15" target="0, 0.8, -1" up="0, 1, 0"/>
		</transform>
		<film type="hdrfilm">
			<integer name="width" value="$resx"/>
			<integer name="height" value="$resy"/>
		</film>
	</sensor>

	<emitter type="constant">
		<rgb name="radiance" value="0.8, 0.85, 1.0"/>
	</emitter>
	<emitter type="directional">
		<vector name="direction" value="-0.4, -1, -0.6"/>
		<rgb name="irradiance" value="2.5, 2.4, 2.2"/>
	</emitter>

	<bsdf type="diffuse" id="Room">
		<rgb name="reflectance" value="0.7, 0.68, 0.64"/>
	</bsdf>
	<bsdf type="diffuse" id="Fur">
		<rgb name="reflectance" value="0.75, 0.62, 0.5"/>
	</bsdf>

	<shape type="rectangle">
		<transform name="to_world">
			<rotate x="1" angle="-90"/>
			<scale value="11"/>
		</transform>
		<ref id="Room"/>
	</shape>
	<shape type="cube">
		<transform name="to_world">
			<scale x="1.2" y="0.6" z="1.2"/>
			<translate x="0" y="0.6" z="8"/>
		</transform>
		<ref id="Room"/>
	</shape>

	<shape type="shapegroup" id="Bunny">
		<shape type="obj">
			<string name="filename" value="../../../shared/scenes/stanford-bunny/bunny.obj"/>
			<ref id="Fur"/>
		</shape>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.961" y="0.961" z="0.961"/>
			<rotate y="1" angle="236.7"/>
			<translate x="-6.4" y="-0.4755" z="-7.9"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="1.067" y="1.067" z="1.067"/>
			<rotate y="1" angle="51.3"/>
			<translate x="-3.2" y="-0.528" z="-7.9"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.706" y="0.706" z="0.706"/>
			<rotate y="1" angle="134.9"/>
			<translate x="0" y="-0.3493" z="-7.9"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.851" y="0.851" z="0.851"/>
			<rotate y="1" angle="291.7"/>
			<translate x="3.2" y="-0.4211" z="-7.9"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="1.08" y="1.08" z="1.08"/>
			<rotate y="1" angle="216.5"/>
			<translate x="6.4" y="-0.5344" z="-7.9"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="1.007" y="1.007" z="1.007"/>
			<rotate y="1" angle="238.1"/>
			<translate x="-6.4" y="-0.4983" z="-4.7"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.78" y="0.78" z="0.78"/>
			<rotate y="1" angle="158.4"/>
			<translate x="-3.2" y="-0.3859" z="-4.7"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="-0.789" y="0.789" z="0.789"/>
			<rotate y="1" angle="326.2"/>
			<translate x="0" y="-0.3904" z="-4.7"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.732" y="0.732" z="0.732"/>
			<rotate y="1" angle="294.8"/>
			<translate x="3.2" y="-0.3622" z="-4.7"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.741" y="0.741" z="0.741"/>
			<rotate y="1" angle="247.3"/>
			<translate x="6.4" y="-0.3666" z="-4.7"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.885" y="0.885" z="0.885"/>
			<rotate y="1" angle="145.7"/>
			<translate x="-6.4" y="-0.4379" z="-1.5"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="1.163" y="1.163" z="1.163"/>
			<rotate y="1" angle="6.7"/>
			<translate x="-3.2" y="-0.5755" z="-1.5"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.733" y="0.733" z="0.733"/>
			<rotate y="1" angle="329.4"/>
			<translate x="0" y="-0.3627" z="-1.5"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.98" y="0.98" z="0.98"/>
			<rotate y="1" angle="32.8"/>
			<translate x="3.2" y="-0.4849" z="-1.5"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="1.243" y="1.243" z="1.243"/>
			<rotate y="1" angle="340.8"/>
			<translate x="6.4" y="-0.615" z="-1.5"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.762" y="0.762" z="0.762"/>
			<rotate y="1" angle="152.4"/>
			<translate x="-6.4" y="-0.377" z="1.7"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.774" y="0.774" z="0.774"/>
			<rotate y="1" angle="112.5"/>
			<translate x="-3.2" y="-0.383" z="1.7"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="1.042" y="1.042" z="1.042"/>
			<rotate y="1" angle="58.9"/>
			<translate x="0" y="-0.5156" z="1.7"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="1.083" y="1.083" z="1.083"/>
			<rotate y="1" angle="18.5"/>
			<translate x="3.2" y="-0.5359" z="1.7"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.794" y="0.794" z="0.794"/>
			<rotate y="1" angle="293.7"/>
			<translate x="6.4" y="-0.3929" z="1.7"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.92" y="0.92" z="0.92"/>
			<rotate y="1" angle="150.8"/>
			<translate x="-6.4" y="-0.4552" z="4.9"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="1.028" y="1.028" z="1.028"/>
			<rotate y="1" angle="171.6"/>
			<translate x="-3.2" y="-0.5087" z="4.9"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="0.912" y="0.912" z="0.912"/>
			<rotate y="1" angle="11"/>
			<translate x="0" y="-0.4513" z="4.9"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="1.099" y="1.099" z="1.099"/>
			<rotate y="1" angle="348.3"/>
			<translate x="3.2" y="-0.5438" z="4.9"/>
		</transform>
	</shape>
	<shape type="instance">
		<ref id="Bunny"/>
		<transform name="to_world">
			<scale x="1.237" y="1.237" z="1.237"/>
			<rotate y="1" angle="238.9"/>
			<translate x="6.4" y="-0.6121" z="4.9"/>
		</transform>
	</shape>

	<shape type="rectangle">
		<transform name="to_world">
			<scale x="11" y="3.5" z="1"/>
			<translate x="0" y="3.5" z="-11"/>
		</transform>
		<ref id="Room"/>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="11" y="3.5" z="1"/>
			<rotate y="1" angle="90"/>
			<translate x="-11" y="3.5" z="0"/>
		</transform>
		<ref id="Room"/>
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="11" y="3.5" z="1"/>
			<rotate y="1" angle="-90"/>
			<translate x="11" y="3.5" z="0"/>
		</transform>
		<ref id="Room"/>
	</shape>
</scene>
