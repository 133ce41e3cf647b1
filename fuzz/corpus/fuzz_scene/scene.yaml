name: my_flat
ceiling_height_m: 2.7
rooms:
  - {name: living, type: room, floor: [[0, 0], [5, 0], [5, 4], [0, 4]],
     floor_material: wood, floor_color: [0.55, 0.4, 0.28], ceiling_color: [0.93, 0.93, 0.92]}
walls:
  - from: [0, 4]
    to: [5, 4]
    material: paint
    color: [0.86, 0.84, 0.78]
    openings:
      - {type: door, offset_m: 3.5, width_m: 0.9, top_m: 2.05}
  - arc: {center: [3.5, 2.5], radius_m: 2.5, start_deg: 0, end_deg: 90, segments: 24}
boxes:
  - {class: table, center: [2.5, 2, 0.73], size: [1.2, 0.8, 0.04], yaw_deg: 10,
     material: wood, color: [0.62, 0.45, 0.3]}
waypoints: [[1, 1], [4, 1], [4, 3]]
waypoints_loop: false
