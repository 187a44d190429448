<?xml version="1.0" encoding="utf-8"?>
<!-- A Cornell-like room that Quasar renders today (diffuse, area light, point light): checks the camera's orientation (red wall and point light on the image's left), fov_axis x (Mitsuba's default), $parameters, twosided, a matrix transform, a disk.
     Reference: the same name with _ref.exr (scripts/mitsuba-refs.sh); test: tests/render/test_mitsuba_import.cpp. -->
<scene version="3.0.0">
    <default name="fov" value="75"/>
    <default name="wall" value="0.7"/>
    <integrator type="path">
        <integer name="max_depth" value="-1"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="$fov"/>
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
        <rgb name="reflectance" value="$wall"/>
    </bsdf>
    <bsdf type="diffuse" id="red">
        <rgb name="reflectance" value="0.7, 0.15, 0.1"/>
    </bsdf>
    <bsdf type="diffuse" id="green">
        <rgb name="reflectance" value="0.15, 0.6, 0.15"/>
    </bsdf>
    <bsdf type="twosided" id="box">
        <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.75, 0.6"/></bsdf>
    </bsdf>
    <bsdf type="diffuse" id="blue">
        <rgb name="reflectance" value="0.1, 0.2, 0.6"/>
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

    <!-- a tall box on the image's right, turned 20 degrees -->
    <shape type="cube">
        <transform name="to_world">
            <scale x="0.2" y="0.45" z="0.2"/>
            <rotate y="1" angle="20"/>
            <translate value="-0.4, 0.45, 0.45"/>
        </transform>
        <ref id="box"/>
    </shape>
    <!-- a short box on the left, by a matrix: rotation of -15 degrees about y, scale 0.2, translation -->
    <shape type="cube">
        <transform name="to_world">
            <matrix value="0.193185 0 -0.051764 0.35  0 0.2 0 0.2  0.051764 0 0.193185 0.0  0 0 0 1"/>
        </transform>
        <ref id="box"/>
    </shape>
    <!-- a blue disk on the back wall, 1 cm in front of it, upper left -->
    <shape type="disk">
        <transform name="to_world">
            <scale value="0.3"/>
            <rotate y="1" angle="180"/>
            <translate value="0.35, 1.3, 0.99"/>
        </transform>
        <ref id="blue"/>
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

    <!-- a point light near the left (x = +1) wall, in front of the boxes -->
    <emitter type="point">
        <point name="position" x="0.6" y="1.5" z="-0.3"/>
        <rgb name="intensity" value="0.8, 0.8, 0.8"/>
    </emitter>
</scene>
