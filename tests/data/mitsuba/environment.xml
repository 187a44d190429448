<?xml version="1.0" encoding="utf-8"?>
<!-- The constant environment (issue 16): an open scene, a diffuse floor (a 4 m square), a diffuse box and a faceted icosphere under a uniform sky of radiance (0.8, 0.9, 1.0); no other light.
     Reference: the same name with _ref.exr (scripts/mitsuba-refs.sh); test: tests/render/test_mitsuba_import.cpp. -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="-1"/>
    </integrator>

    <sensor type="perspective">
        <string name="fov_axis" value="y"/>
        <float name="fov" value="60"/>
        <transform name="to_world">
            <lookat origin="0, 1.6, -2.4" target="0, 0.3, 0.3" up="0, 1, 0"/>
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
    <bsdf type="diffuse" id="floor">
        <rgb name="reflectance" value="0.6, 0.6, 0.55"/>
    </bsdf>
    <bsdf type="diffuse" id="orange">
        <rgb name="reflectance" value="0.8, 0.4, 0.1"/>
    </bsdf>
    <bsdf type="diffuse" id="white">
        <rgb name="reflectance" value="0.75, 0.75, 0.75"/>
    </bsdf>
    <shape type="rectangle">
        <transform name="to_world"><scale value="2"/><rotate x="1" angle="-90"/></transform>
        <ref id="floor"/>
    </shape>
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.3"/>
            <rotate y="1" angle="30"/>
            <translate value="-0.45, 0.3, 0.3"/>
        </transform>
        <ref id="orange"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="icosphere.ply"/>
        <boolean name="face_normals" value="true"/>
        <transform name="to_world"><scale value="0.35"/><translate value="0.45, 0.35, 0.1"/></transform>
        <ref id="white"/>
    </shape>

    <emitter type="constant">
        <rgb name="radiance" value="0.8, 0.9, 1.0"/>
    </emitter>
</scene>
