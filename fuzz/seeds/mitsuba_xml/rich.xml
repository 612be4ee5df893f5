<scene version="3.0.0">
    <default name="spp" value="4"/>
    <include filename="inc.xml"/>
    <integrator type="path"><integer name="max_depth" value="5"/></integrator>
    <sensor type="perspective"><float name="fov" value="40"/><string name="fov_axis" value="smaller"/>
        <transform name="to_world"><lookat origin="0, 1, -3" target="0, 0, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="24"/><rfilter type="box"/></film></sensor>
    <texture type="bitmap" id="tex"><string name="filename" value="t.png"/><transform name="to_uv"><scale x="2" y="2"/><rotate angle="30"/></transform></texture>
    <bsdf type="twosided" id="w"><bsdf type="diffuse"><ref name="reflectance" id="tex"/></bsdf></bsdf>
    <bsdf type="roughconductor" id="m"><float name="alpha" value="0.2"/><string name="material" value="Au"/></bsdf>
    <bsdf type="mask" id="k"><texture type="checkerboard" name="opacity"/><bsdf type="roughplastic"/></bsdf>
    <shape type="obj"><string name="filename" value="box.obj"/><ref id="w"/><transform name="to_world"><scale value="2"/><rotate y="1" angle="30"/><translate z="1"/></transform></shape>
    <shape type="ply"><string name="filename" value="tri.ply"/><ref id="m"/></shape>
    <shape type="rectangle"><ref id="k"/><boolean name="flip_normals" value="true"/><emitter type="area"><rgb name="radiance" value="5"/></emitter></shape>
    <shape type="sphere"><float name="radius" value="0.5"/><bsdf type="principled"><float name="metallic" value="0.5"/></bsdf></shape>
    <shape type="cube"><ref id="inc"/></shape>
    <shape type="disk"><bsdf type="dielectric"/></shape>
    <emitter type="envmap"><string name="filename" value="env.exr"/><transform name="to_world"><rotate x="1" angle="-90"/></transform></emitter>
    <emitter type="spot"><float name="cutoff_angle" value="30"/></emitter>
    <emitter type="point"><point name="position" x="1" y="2" z="3"/></emitter>
</scene>
