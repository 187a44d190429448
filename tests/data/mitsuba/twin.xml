<?xml version="1.0" encoding="utf-8"?>
<!-- The glTF twin (issue 16 item 4): a closed room of rectangles (x in [-1, 1], y in [0, 2],
     z in [-1, 1]; every wall one-sided, facing in), a faceted rough-plastic icosphere (GGX,
     alpha 0.25 = glTF roughness 0.5, int_ior 1.5), a diffuse cube and a square area light under
     the ceiling. The camera looks along +z, so +x (the red wall) is on the image's left.
     The reference is twin_ref.exr (scripts/mitsuba-refs.sh). The glTF helper writes the same scene
     as glTF from this file. -->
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
    <bsdf type="diffuse" id="cube_white">
        <rgb name="reflectance" value="0.8, 0.75, 0.6"/>
    </bsdf>
    <bsdf type="roughplastic" id="blue_plastic">
        <string name="distribution" value="ggx"/>
        <float name="alpha" value="0.25"/>
        <float name="int_ior" value="1.5"/>
        <float name="ext_ior" value="1.0"/>
        <rgb name="diffuse_reflectance" value="0.1, 0.2, 0.6"/>
        <boolean name="nonlinear" value="false"/>
    </bsdf>
    <bsdf type="diffuse" id="black">
        <rgb name="reflectance" value="0, 0, 0"/>
    </bsdf>

    <!-- floor, y = 0, facing +y -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate x="1" angle="-90"/>
        </transform>
        <ref id="white"/>
    </shape>
    <!-- ceiling, y = 2, facing -y -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate x="1" angle="90"/>
            <translate value="0, 2, 0"/>
        </transform>
        <ref id="white"/>
    </shape>
    <!-- back wall, z = 1, facing -z -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate y="1" angle="180"/>
            <translate value="0, 1, 1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <!-- front wall (behind the camera), z = -1, facing +z -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="0, 1, -1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <!-- x = +1 (image left), facing -x: red -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate y="1" angle="-90"/>
            <translate value="1, 1, 0"/>
        </transform>
        <ref id="red"/>
    </shape>
    <!-- x = -1 (image right), facing +x: green -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate y="1" angle="90"/>
            <translate value="-1, 1, 0"/>
        </transform>
        <ref id="green"/>
    </shape>

    <!-- the rough-plastic object: a faceted icosphere of radius 0.35 resting on the floor -->
    <shape type="ply">
        <string name="filename" value="icosphere.ply"/>
        <boolean name="face_normals" value="true"/>
        <transform name="to_world">
            <scale value="0.35"/>
            <translate value="0.4, 0.35, 0.35"/>
        </transform>
        <ref id="blue_plastic"/>
    </shape>

    <!-- the diffuse object: a cube of side 0.5, turned 30 degrees about +y -->
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.25"/>
            <rotate y="1" angle="30"/>
            <translate value="-0.4, 0.25, 0.4"/>
        </transform>
        <ref id="cube_white"/>
    </shape>

    <!-- the light: a 0.5 x 0.5 square 2 cm under the ceiling, facing down -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.25"/>
            <rotate x="1" angle="90"/>
            <translate value="0, 1.98, 0"/>
        </transform>
        <ref id="black"/>
        <emitter type="area">
            <rgb name="radiance" value="12, 12, 12"/>
        </emitter>
    </shape>
</scene>
