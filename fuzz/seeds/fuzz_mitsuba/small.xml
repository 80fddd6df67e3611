<?xml version="1.0"?>
<scene version="3.0.0">
  <default name="spp" value="4"/>
  <default name="depth" value="5"/>
  <integrator type="path"><integer name="max_depth" value="$depth"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="40"/>
    <string name="fov_axis" value="smaller"/>
    <transform name="to_world"><lookat origin="0, 1, 4" target="0, 1, 0" up="0, 1, 0"/></transform>
    <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
    <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="24"/></film>
  </sensor>
  <texture type="bitmap" id="tex"><string name="filename" value="tex.pfm"/></texture>
  <bsdf type="twosided" id="white">
    <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.7, 0.6"/></bsdf>
  </bsdf>
  <bsdf type="diffuse" id="textured"><ref name="reflectance" id="tex"/></bsdf>
  <bsdf type="roughconductor" id="gold">
    <string name="material" value="Au"/><float name="alpha" value="0.2"/><string name="distribution" value="ggx"/>
  </bsdf>
  <bsdf type="roughplastic" id="plastic">
    <float name="alpha" value="0.1"/><float name="int_ior" value="1.5"/>
    <spectrum name="diffuse_reflectance" value="400:0.2, 700:0.4"/>
  </bsdf>
  <bsdf type="dielectric" id="glass"><string name="int_ior" value="bk7"/><float name="ext_ior" value="1"/></bsdf>
  <shape type="obj">
    <string name="filename" value="mesh.obj"/><ref id="white"/>
    <transform name="to_world"><scale value="2"/><rotate y="1" angle="30"/><translate x="-1"/></transform>
  </shape>
  <shape type="ply"><string name="filename" value="mesh.ply"/><ref id="textured"/><boolean name="face_normals" value="true"/></shape>
  <shape type="rectangle">
    <transform name="to_world"><matrix value="1 0 0 0 0 0 1 2 0 -1 0 0 0 0 0 1"/></transform>
    <emitter type="area"><rgb name="radiance" value="10"/></emitter>
  </shape>
  <shape type="sphere"><point name="center" x="0" y="0.5" z="0"/><float name="radius" value="0.5"/><ref id="glass"/></shape>
  <shape type="cube"><ref id="gold"/><boolean name="flip_normals" value="true"/></shape>
  <shape type="shapegroup" id="group">
    <shape type="disk"><ref id="plastic"/></shape>
    <shape type="sphere"><float name="radius" value="0.1"/></shape>
  </shape>
  <shape type="instance"><ref id="group"/><transform name="to_world"><translate x="1" y="2" z="3"/></transform></shape>
  <emitter type="point"><point name="position" value="0, 2, 0"/><rgb name="intensity" value="5"/></emitter>
  <emitter type="spot"><transform name="to_world"><lookat origin="0 2 0" target="0 0 0"/></transform>
    <float name="cutoff_angle" value="30"/><float name="beam_width" value="20"/></emitter>
  <emitter type="directional"><vector name="direction" value="0, -1, 0"/><rgb name="irradiance" value="1"/></emitter>
  <emitter type="envmap"><string name="filename" value="tex.hdr"/><float name="scale" value="0.5"/></emitter>
</scene>
