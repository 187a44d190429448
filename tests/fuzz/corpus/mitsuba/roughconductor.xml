<?xml version="1.0" encoding="utf-8"?>
<!-- Rough conductors (issue 16): gold (Mitsuba's named material Au) GGX alpha 0.3 on a faceted icosphere, and an anisotropic copper box (eta/k given, alpha_u 0.05, alpha_v 0.3), in the room with the area light.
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
    <bsdf type="roughconductor" id="gold">
        <string name="distribution" value="ggx"/>
        <string name="material" value="Au"/>
        <float name="alpha" value="0.3"/>
    </bsdf>
    <bsdf type="roughconductor" id="copper">
        <string name="distribution" value="ggx"/>
        <rgb name="eta" value="0.201005, 0.92375, 1.10222"/>
        <rgb name="k" value="3.91326, 2.45305, 2.14209"/>
        <float name="alpha_u" value="0.05"/>
        <float name="alpha_v" value="0.3"/>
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
        <transform name="to_world"><scale value="0.35"/><translate value="0.4, 0.35, 0.35"/></transform>
        <ref id="gold"/>
    </shape>
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.25"/>
            <rotate y="1" angle="30"/>
            <translate value="-0.4, 0.25, 0.4"/>
        </transform>
        <ref id="copper"/>
    </shape>

    <!-- the light: a square 2 cm under the ceiling, facing down -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.25"/>
            <rotate x="1" angle="90"/>
            <translate value="0, 1.98, 0"/>
        </transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0, 0, 0"/></bsdf>
        <emitter type="area"><rgb name="radiance" value="12, 12, 12"/></emitter>
    </shape>
</scene>
