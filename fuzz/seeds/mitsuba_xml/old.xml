<?xml version="1.0"?>
<scene version="0.5.0">
    <integrator type="path"><integer name="maxDepth" value="3"/></integrator>
    <sensor type="perspective"><float name="fov" value="45"/><transform name="toWorld"><lookAt origin="0,0,-5" target="0,0,0" up="0,1,0"/></transform></sensor>
    <shape type="obj"><string name="filename" value="box.obj"/><bsdf type="plastic"><float name="intIOR" value="1.7"/><srgb name="diffuseReflectance" value="#808080"/></bsdf></shape>
</scene>
