// POV-Ray 3.7 version of data/scenes/fig5b.cvg (the paper's Figure 5(b) scene: a
// glass sphere over a checkerboard; Declare=Glass=0 for the opaque variant), for a
// pixel-for-pixel comparison with fieldvol's renderer (bench/povray_compare.sh,
// tests/cli/povray.sh). Render with
//   povray +Ifig5b.pov +Ofig5b_pov.exr +FE +W320 +H240 -A -D [Declare=Glass=0]
// (+FE: OpenEXR, linear, like `render -o x.exr`). Every number must match fig5b.cvg;
// data/peers/povray/README.md explains the mapping.
//
// Coordinates: the same as fieldvol's (right-handed, y up). POV-Ray is left-handed by
// default; the camera's `right` vector is negated (given before look_at, which keeps
// the handedness), which mirrors the image so the scene needs no mirroring at all.
#version 3.7;
global_settings {
  assumed_gamma 1.0          // linear maths; +FE output is linear
  ambient_light rgb 1        // fieldvol: ambient light (1, 1, 1)
  max_trace_level 5
}

#declare Radius  = 0.5;
#declare FloorY  = -0.6;
#declare Thick   = 0.1;
#declare HalfX   = 4;
#declare ZNear   = 3;
#declare ZFar    = -5;
#declare Square  = 0.5;

// fieldvol `fov` is vertical; POV-Ray's `angle` is horizontal: tan(h/2) = aspect tan(v/2).
#ifndef (FovV) #declare FovV = 40; #end   // override: povray Declare=FovV=10
#declare Aspect  = image_width / image_height;
#declare FovH    = 2 * degrees(atan(Aspect * tan(radians(FovV / 2))));

camera {
  perspective
  location <0, 1.2, 4>
  up y
  right -x * Aspect          // negative: right-handed, like fieldvol
  sky y
  angle FovH
  look_at <0, -0.19, 0>
}

background { rgb 0 }

// fieldvol: light directional { direction = (-1, -2, -1) } (the direction light travels)
#declare LightDir = <-1, -2, -1>;
light_source {
  -1000 * vnormalize(LightDir)
  color rgb 1
  parallel
  point_at <0, 0, 0>
}

// Glass = 1 (default; fieldvol: param glass = 1): the glass sphere of Figure 5(b).
// Fully filtering white (no colour of its own: ambient and diffuse are scaled by
// 1 - filter = 0, and phong is 0 because fieldvol's glass has no highlight), ior `Ior`,
// no `reflection` (so no Fresnel or any other reflection at the surface; total
// internal reflection still happens, as in fieldvol), no fade, no photons (no caustics).
// Shadow rays pass through a filter-1 white object unattenuated (fieldvol: exp(-tau) of
// its opacity 1e-7 per Delta, 0.9998).
// Glass = 0 (Declare=Glass=0; fieldvol: --set glass=0): the opaque sphere, Phong as
// fieldvol's shade(): albedo*(ka*ambient + kd*N.L) + ks*(R.V)^shininess, i.e.
// finish { ambient ka  diffuse kd  phong ks  phong_size shininess } with brilliance 1,
// no `specular`, no `diffuse albedo`, no reflection.
#ifndef (Glass) #declare Glass = 1; #end
#ifndef (Ior) #declare Ior = 1.5; #end     // fieldvol: param ior
sphere {
  <0, 0, 0>, Radius
  #if (Glass)
    pigment { rgbf <1, 1, 1, 1> }
    finish { ambient 0  diffuse 0  phong 0  specular 0  reflection 0 }
    interior { ior Ior }
  #else
    pigment { rgb <0.9, 0.35, 0.2> }
    finish { ambient 0.1  diffuse 0.7  phong 0.5  phong_size 40  specular 0  brilliance 1 }
  #end
}

// The checker board: checker colour 1 where floor(x/s)+floor(y/s)+floor(z/s) is even,
// as fieldvol's checker() = 0.
box {
  <-HalfX, FloorY - Thick, ZFar>, <HalfX, FloorY, ZNear>
  pigment { checker color rgb <0.9, 0.9, 0.85> color rgb <0.1, 0.2, 0.5> scale Square }
  finish { ambient 0.1  diffuse 0.7  phong 0  specular 0  brilliance 1 }
}
