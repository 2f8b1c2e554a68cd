# wall.yaml (`climbtime run --wall`): the wall and what ties the images to it. Schema and every
# default: pipeline/wall/_config.py; artefact: pipeline/wall/README.md.
#
# Wall-plane coordinates (u, v) in metres: u along the wall to the right, v up its surface; the wall
# frame W is gravity aligned, X = (u, v cos tilt, v sin tilt).
type: planar                 # planar | fronto_parallel (no references: approximate) | sfm (non-planar)
plane:
  tilt_deg: 0.0              # overhang, degrees (the top leans towards the camera)
tracking:
  camera: moving             # static: one homography; moving: tracked frame to frame, re-anchored
references:
  points:                    # e.g. plywood panel corners (1.22 x 2.44 m), read off `climbtime wall frame`
    - {name: panel corner A, wall_uv_m: [0.0, 0.0], pixels: {0: [102.5, 611.0]}}
    - {name: panel corner B, wall_uv_m: [1.22, 0.0], pixels: {0: [498.0, 604.5]}}
    - {name: panel corner C, wall_uv_m: [0.0, 2.44], pixels: {0: [110.0, 95.5]}}
    - {name: panel corner D, wall_uv_m: [1.22, 2.44], pixels: {0: [490.5, 101.0], "8.5s": [260.0, 330.0]}}
  markers:                   # ArUco markers found automatically in every frame
    dictionary: DICT_4X4_50
    items:
      - {id: 1, size_m: 0.15, centre_uv_m: [0.3, 0.45]}
# grid: {preset: moonboard}  # then points may name holes: {hole: A18, pixels: {...}}
# fronto_parallel: {climber_height_px: 420}   # scale of the no-reference fallback
# sfm: {photos: wall_photos/, known_distance: {photo_a: a.jpg, photo_b: b.jpg, distance_m: 2.0}}
