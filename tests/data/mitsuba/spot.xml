<?xml version="1.0" encoding="utf-8"?>
<!-- A spot light (issue 16): in the room, lit only by a spot 0.3 m under the ceiling on the left, aimed down at the floor in front of the box (cutoff 30 degrees, beam width 20).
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
    <bsdf type="diffuse" id="box">
        <rgb name="reflectance" value="0.8, 0.75, 0.6"/>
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
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.25"/>
            <rotate y="1" angle="30"/>
            <translate value="-0.3, 0.25, 0.4"/>
        </transform>
        <ref id="box"/>
    </shape>
    <emitter type="spot">
        <transform name="to_world">
            <lookat origin="0.5, 1.7, -0.2" target="0.1, 0, 0.3" up="0, 0, 1"/>
        </transform>
        <rgb name="intensity" value="6, 6, 6"/>
        <float name="cutoff_angle" value="30"/>
        <float name="beam_width" value="20"/>
    </emitter>
</scene>
