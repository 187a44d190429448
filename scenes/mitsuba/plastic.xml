<?xml version="1.0" encoding="utf-8"?>
<!-- Plastics (issue 16): a smooth plastic icosphere (int_ior 1.5, Mitsuba's plastic) and a rough plastic box (GGX alpha 0.1, polypropylene, nonlinear) in the room with the area light.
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
            <integer name="width" value="320"/>
            <integer name="height" value="240"/>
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
    <bsdf type="plastic" id="red_plastic">
        <rgb name="diffuse_reflectance" value="0.6, 0.1, 0.1"/>
        <float name="int_ior" value="1.5"/>
        <float name="ext_ior" value="1.0"/>
    </bsdf>
    <bsdf type="roughplastic" id="rough_plastic">
        <string name="distribution" value="ggx"/>
        <float name="alpha" value="0.1"/>
        <rgb name="diffuse_reflectance" value="0.2, 0.5, 0.3"/>
        <boolean name="nonlinear" value="true"/>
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
        <ref id="red_plastic"/>
    </shape>
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.25"/>
            <rotate y="1" angle="30"/>
            <translate value="-0.4, 0.25, 0.4"/>
        </transform>
        <ref id="rough_plastic"/>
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
