<?xml version="1.0" encoding="utf-8"?>
<!-- Thin dielectric: a pane of Mitsuba's thindielectric (int_ior 1.9, ext_ior air) standing on the floor, turned 30 degrees, in front of a diffuse orange icosphere, in the room with a large (1 m) area light, which keeps the noise of the light passing through the pane moderate (it reaches the floor behind the pane by BSDF sampling only: the pane blocks shadow rays in both renderers).
     Reference: the same name with _ref.exr (scripts/mitsuba-refs.sh); test: tests/render/test_mitsuba_import.cpp. -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="-1"/>
    </integrator>

    <sensor type="perspective">
        <string name="fov_axis" value="y"/>
        <float name="fov" value="60"/>
        <transform name="to_world">
            <lookat origin="0, 1.1, -0.95" target="0, 0.6, 0.5" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="64"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="48"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <bsdf type="diffuse" id="white">
        <rgb name="reflectance" value="0.7, 0.7, 0.7"/>
    </bsdf>
    <bsdf type="diffuse" id="red">
        <rgb name="reflectance" value="0.7, 0.15, 0.1"/>
    </bsdf>
    <bsdf type="diffuse" id="green">
        <rgb name="reflectance" value="0.15, 0.6, 0.15"/>
    </bsdf>
    <bsdf type="diffuse" id="orange">
        <rgb name="reflectance" value="0.8, 0.4, 0.1"/>
    </bsdf>
    <bsdf type="thindielectric" id="pane">
        <float name="int_ior" value="1.9"/>
    </bsdf>

    <!-- the room: x in [-1, 1], y in [0, 2], z in [-1, 1], one-sided walls facing in -->
    <shape type="rectangle">
        <transform name="to_world"><rotate x="1" angle="-90"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><rotate x="1" angle="90"/><translate value="0, 2, 0"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><rotate y="1" angle="180"/><translate value="0, 1, 1"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><translate value="0, 1, -1"/></transform>
        <ref id="white"/>
    </shape>
    <!-- x = +1 is on the image's left (the camera looks along +z) -->
    <shape type="rectangle">
        <transform name="to_world"><rotate y="1" angle="-90"/><translate value="1, 1, 0"/></transform>
        <ref id="red"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><rotate y="1" angle="90"/><translate value="-1, 1, 0"/></transform>
        <ref id="green"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="icosphere.ply"/>
        <boolean name="face_normals" value="true"/>
        <transform name="to_world"><scale value="0.3"/><translate value="0.2, 0.3, 0.55"/></transform>
        <ref id="orange"/>
    </shape>
    <!-- the pane: 0.9 m wide, 0.8 m high, standing on the floor in front of the sphere, turned 30 degrees -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.45" y="0.4"/>
            <rotate y="1" angle="30"/>
            <translate value="0.05, 0.4, 0.1"/>
        </transform>
        <ref id="pane"/>
    </shape>

    <!-- the light: a square 2 cm under the ceiling, facing down -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.5"/>
            <rotate x="1" angle="90"/>
            <translate value="0, 1.98, 0"/>
        </transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0, 0, 0"/></bsdf>
        <emitter type="area"><rgb name="radiance" value="4, 4, 4"/></emitter>
    </shape>
</scene>
