// strux viewer: draws the building map and its 3D scene graph from window.STRUX_DATA
// ({title, graph: scene_graph.json, trajectory: [[x,y,z]...], class_colors, counts_element_id,
// rendered_title}) with three.js r111 (global THREE, classic scripts). The map is drawn in the
// world frame; the graph's layers (keyframes, components, rooms and doors, storeys) are stacked
// above it, each at its own height along up, as in the scene-graph figures of the paper.
(function () {
  'use strict';

  var D = window.STRUX_DATA;
  var G = D.graph;
  var V3 = THREE.Vector3;

  // ---- Colours and layer descriptions (class colours come from the C++ side). ----
  var COLORS = {
    wall: D.class_colors.wall, floor: D.class_colors.floor, room: '#2f9e52',
    corridor: '#9b59b6', door: '#d9534f', keyframe: '#4d4d4d', storey: '#e6a117',
    trajectory: '#c0392b'
  };
  var EDGE_COLORS = {
    observed_in: '#a0a0a0', bounds: '#3f6fbf', adjacent_to: '#d9534f', contains: '#2f9e52'
  };
  var LAYERS = [
    {key: 'keyframe', name: 'Keyframes', color: COLORS.keyframe},
    {key: 'component', name: 'Walls & floors', color: COLORS.wall},
    {key: 'room', name: 'Rooms, corridors & doors', color: COLORS.room},
    {key: 'storey', name: 'Storeys', color: COLORS.storey}
  ];
  var LAYER_OF = {keyframe: 0, component: 1, room: 2, door: 2, storey: 3};

  function vec(a) { return new V3(a[0], a[1], a[2]); }
  function mean(points) {
    var m = new V3();
    points.forEach(function (p) { m.add(p); });
    return points.length ? m.multiplyScalar(1 / points.length) : m;
  }

  // ---- World frame: up and two horizontal axes. ----
  var up = vec(G.up_world);
  if (up.lengthSq() === 0) up.set(0, 0, 1);
  up.normalize();
  var seed = Math.abs(up.x) < 0.9 ? new V3(1, 0, 0) : new V3(0, 1, 0);
  var e1 = new V3().crossVectors(up, seed).normalize();
  var e2 = new V3().crossVectors(up, e1);

  // ---- Geometry of the map and the extent it covers (heights along up, horizontal box). ----
  var ext = {h0: Infinity, h1: -Infinity, a0: Infinity, a1: -Infinity, b0: Infinity, b1: -Infinity};
  function grow(p) {
    var h = p.dot(up), a = p.dot(e1), b = p.dot(e2);
    ext.h0 = Math.min(ext.h0, h); ext.h1 = Math.max(ext.h1, h);
    ext.a0 = Math.min(ext.a0, a); ext.a1 = Math.max(ext.a1, a);
    ext.b0 = Math.min(ext.b0, b); ext.b1 = Math.max(ext.b1, b);
  }
  function keyframePosition(k) {
    var T = k.T_world_camera;  // row-major 4x4
    return new V3(T[3], T[7], T[11]);
  }
  function componentAnchor(c) { return vec(c.centroid_world); }
  G.components.forEach(function (c) {
    c.segments.forEach(function (s) { s.polygon_world.forEach(function (p) { grow(vec(p)); }); });
    if (!c.segments.length) grow(componentAnchor(c));
  });
  G.rooms.forEach(function (r) {
    r.polygon_world.forEach(function (p) { grow(vec(p)); });
    grow(vec(r.center_world));
  });
  G.doors.forEach(function (d) { grow(vec(d.center_world)); });
  G.keyframes.forEach(function (k) { grow(keyframePosition(k)); });
  D.trajectory.forEach(function (p) { grow(vec(p)); });
  if (!isFinite(ext.h0)) ext = {h0: 0, h1: 0, a0: -1, a1: 1, b0: -1, b1: 1};
  var extent = Math.max(ext.a1 - ext.a0, ext.b1 - ext.b0, 1.0);
  var gap = Math.max(0.75, 0.22 * extent);  // height between two graph layers
  var radius = gap * 0.07;                  // node sphere radius
  function layerHeight(layer) { return ext.h1 + gap * (layer + 1); }
  // A node of `layer` above world point p: p moved along up to the layer's height.
  function lift(p, layer) {
    return p.clone().addScaledVector(up, layerHeight(layer) - p.dot(up));
  }

  // ---- three.js scene. ----
  var container = document.getElementById('strux-canvas');
  var renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(window.innerWidth, window.innerHeight);
  container.appendChild(renderer.domElement);
  var scene = new THREE.Scene();
  scene.background = new THREE.Color('#f3f3f0');
  scene.add(new THREE.AmbientLight(0xffffff, 0.6));
  var sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.copy(up).multiplyScalar(10).addScaledVector(e1, 4).addScaledVector(e2, 2);
  scene.add(sun);

  function group() { var g = new THREE.Group(); scene.add(g); return g; }
  var groups = {
    wall: group(), floor: group(), rooms: group(), doors: group(), trajectory: group(),
    edges: group()
  };
  var layerGroups = LAYERS.map(function () { return group(); });
  var anchorGroups = LAYERS.map(function () { return group(); });
  var pickables = [];

  function setAttr(geometry, name, attribute) {
    if (geometry.setAttribute) geometry.setAttribute(name, attribute);
    else geometry.addAttribute(name, attribute);
  }
  function lineGeometry(points) {
    var g = new THREE.BufferGeometry();
    var a = new Float32Array(points.length * 3);
    points.forEach(function (p, i) { a[3 * i] = p.x; a[3 * i + 1] = p.y; a[3 * i + 2] = p.z; });
    setAttr(g, 'position', new THREE.BufferAttribute(a, 3));
    return g;
  }
  // Triangles of a planar world polygon: projected on its plane, cut by three's ear clipper.
  function polygonMesh(points, normal, material) {
    var n = normal.clone().normalize();
    var s = Math.abs(n.x) < 0.9 ? new V3(1, 0, 0) : new V3(0, 1, 0);
    var u = new V3().crossVectors(n, s).normalize();
    var w = new V3().crossVectors(n, u);
    var flat = points.map(function (p) { return new THREE.Vector2(p.dot(u), p.dot(w)); });
    var faces = THREE.ShapeUtils.triangulateShape(flat, []);
    var g = lineGeometry(points);
    // Front faces look along the plane's normal (toward the free space the camera saw the
    // surface from), so that with FrontSide culling walls hide only when seen from behind.
    var index = [];
    var ab = new V3(), ac = new V3();
    faces.forEach(function (f) {
      ab.subVectors(points[f[1]], points[f[0]]);
      ac.subVectors(points[f[2]], points[f[0]]);
      if (ab.cross(ac).dot(n) >= 0) index.push(f[0], f[1], f[2]);
      else index.push(f[0], f[2], f[1]);
    });
    g.setIndex(index);
    return new THREE.Mesh(g, material);
  }
  function darker(hex, f) { return new THREE.Color(hex).multiplyScalar(f); }

  function label(text, color, height) {
    var canvas = document.createElement('canvas');
    var ctx = canvas.getContext('2d');
    var font = 'bold 40px sans-serif';
    ctx.font = font;
    canvas.width = Math.ceil(ctx.measureText(text).width) + 20;
    canvas.height = 56;
    ctx.font = font;
    ctx.fillStyle = 'rgba(255, 255, 255, 0.85)';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.strokeStyle = color;
    ctx.lineWidth = 4;
    ctx.strokeRect(2, 2, canvas.width - 4, canvas.height - 4);
    ctx.fillStyle = color;
    ctx.textBaseline = 'middle';
    ctx.fillText(text, 10, canvas.height / 2 + 1);
    var tex = new THREE.CanvasTexture(canvas);
    tex.minFilter = THREE.LinearFilter;
    tex.generateMipmaps = false;
    var sprite = new THREE.Sprite(new THREE.SpriteMaterial({map: tex, depthTest: false}));
    sprite.scale.set(height * canvas.width / canvas.height, height, 1);
    sprite.renderOrder = 10;
    return sprite;
  }

  // ---- The map: planes by class, room outlines with labels, doors, trajectory. ----
  var info = {};  // "kind:id" -> text shown on click
  var mapCounts = {wall: 0, floor: 0};
  var planeMaterials = [];  // culled from behind unless "planes from behind" is on
  G.components.forEach(function (c) {
    var name = 'component:' + c.id;
    var color = COLORS[c.label] || '#888888';
    var mat = new THREE.MeshBasicMaterial({
      color: color, side: THREE.FrontSide, polygonOffset: true, polygonOffsetFactor: 1,
      polygonOffsetUnits: 1
    });
    planeMaterials.push(mat);
    var edge = new THREE.LineBasicMaterial({color: darker(color, 0.55)});
    var g = groups[c.label] || groups.wall;
    mapCounts[c.label] = (mapCounts[c.label] || 0) + 1;
    c.segments.forEach(function (s) {
      var pts = s.polygon_world.map(vec);
      if (pts.length < 3) return;
      var mesh = polygonMesh(pts, vec(c.normal_world), mat);
      mesh.userData.node = name;
      g.add(mesh);
      pickables.push(mesh);
      g.add(new THREE.LineLoop(lineGeometry(pts), edge));
    });
  });
  G.rooms.forEach(function (r) {
    var color = COLORS[r.type] || COLORS.room;
    var pts = r.polygon_world.map(function (p) { return vec(p).addScaledVector(up, 0.02); });
    if (pts.length >= 3) {
      var fill = polygonMesh(pts, up, new THREE.MeshBasicMaterial({
        color: color, transparent: true, opacity: 0.25, side: THREE.DoubleSide, depthWrite: false
      }));
      fill.userData.node = 'room:' + r.id;
      groups.rooms.add(fill);
      pickables.push(fill);
      groups.rooms.add(new THREE.LineLoop(lineGeometry(pts), new THREE.LineBasicMaterial({color: color})));
    }
    var tag = label(r.type + ' ' + r.id, color, Math.max(0.25, gap * 0.22));
    tag.position.copy(vec(r.center_world).addScaledVector(up, 0.3));
    groups.rooms.add(tag);
  });
  G.doors.forEach(function (d) {
    var c = vec(d.center_world);
    var post = new THREE.Line(lineGeometry([c, c.clone().addScaledVector(up, 2.0)]),
                              new THREE.LineBasicMaterial({color: COLORS.door}));
    groups.doors.add(post);
    var knob = new THREE.Mesh(new THREE.SphereBufferGeometry(0.1, 12, 8),
                              new THREE.MeshLambertMaterial({color: COLORS.door}));
    knob.position.copy(c).addScaledVector(up, 1.0);
    knob.userData.node = 'door:' + d.id;
    groups.doors.add(knob);
    pickables.push(knob);
  });
  if (D.trajectory.length >= 2) {
    groups.trajectory.add(new THREE.Line(lineGeometry(D.trajectory.map(vec)),
                                         new THREE.LineBasicMaterial({color: COLORS.trajectory})));
  }

  // ---- The scene-graph layers above the map. ----
  var nodes = {};  // "kind:id" -> {kind, layer, position, mesh}
  var counts = {keyframe: 0, component: 0, room: 0, door: 0, storey: 0, edge: 0};
  var sphere = new THREE.SphereBufferGeometry(1, 16, 12);
  var anchorMaterial = new THREE.LineBasicMaterial({color: 0x9a9a9a, transparent: true, opacity: 0.45});
  function addNode(kind, id, anchor, color, scale, text) {
    var name = kind + ':' + id;
    var layer = LAYER_OF[kind];
    var pos = lift(anchor, layer);
    var mesh = new THREE.Mesh(sphere, new THREE.MeshLambertMaterial({color: color}));
    mesh.scale.setScalar(radius * scale);
    mesh.position.copy(pos);
    mesh.userData.node = name;
    layerGroups[layer].add(mesh);
    pickables.push(mesh);
    anchorGroups[layer].add(new THREE.Line(lineGeometry([anchor, pos]), anchorMaterial));
    nodes[name] = {kind: kind, layer: layer, position: pos, mesh: mesh};
    info[name] = text;
    counts[kind] += 1;
  }
  function list(a) { return a.length ? a.join(', ') : '-'; }
  function fixed(x) { return Number(x).toFixed(2); }

  var kfInside = {};
  G.edges.forEach(function (e) {
    if (e.type === 'contains' && e.target.indexOf('keyframe:') === 0) {
      kfInside[e.source] = (kfInside[e.source] || 0) + 1;
    }
  });
  G.keyframes.forEach(function (k) {
    addNode('keyframe', k.id, keyframePosition(k), COLORS.keyframe, 0.55,
            'keyframe ' + k.id + '\nframe: ' + k.frame + '\ntimestamp: ' + k.timestamp);
  });
  var anchors = {};
  G.components.forEach(function (c) {
    anchors[c.id] = componentAnchor(c);
    addNode('component', c.id, anchors[c.id], COLORS[c.label] || '#888888', 1.0,
            'component ' + c.id + '\nlabel: ' + c.label + '\nobservations: ' + c.observations +
            '\nmissed: ' + c.missed + '\nframes: ' + c.first_frame + ' - ' + c.last_frame +
            '\nsegments: ' + c.segments.length + '\nkeyframes: ' + c.keyframes.length +
            '\nplane: n = (' + c.normal_world.map(fixed).join(', ') + '), d = ' + fixed(c.d_world));
  });
  var roomCenters = {};
  G.rooms.forEach(function (r) {
    roomCenters[r.id] = vec(r.center_world);
    addNode('room', r.id, roomCenters[r.id], COLORS[r.type] || COLORS.room, 1.2,
            r.type + ' ' + r.id + '\nwalls: ' + list(r.walls) + '\nfloor: ' +
            (r.floor >= 0 ? r.floor : '-') + '\nkeyframes inside: ' + (kfInside['room:' + r.id] || 0));
    var tag = label(r.type + ' ' + r.id, COLORS[r.type] || COLORS.room, Math.max(0.2, gap * 0.16));
    tag.position.copy(nodes['room:' + r.id].position).addScaledVector(up, radius * 2.6);
    layerGroups[LAYER_OF.room].add(tag);
  });
  G.doors.forEach(function (d) {
    addNode('door', d.id, vec(d.center_world), COLORS.door, 0.7,
            'door ' + d.id + '\nwall: ' + (d.wall >= 0 ? d.wall : '-') + '\njoins: ' +
            list(d.spaces.map(function (s) { return 'space ' + s; })) + '\nwidth: ' +
            fixed(d.width_m) + ' m');
  });
  G.storeys.forEach(function (s) {
    var pts = s.floors.filter(function (f) { return anchors[f]; }).map(function (f) { return anchors[f]; });
    if (!pts.length) pts = s.rooms.filter(function (r) { return roomCenters[r]; }).map(function (r) { return roomCenters[r]; });
    if (!pts.length) pts = [new V3().addScaledVector(e1, (ext.a0 + ext.a1) / 2).addScaledVector(e2, (ext.b0 + ext.b1) / 2)];
    var anchor = mean(pts);
    anchor.addScaledVector(up, s.height_m - anchor.dot(up));
    addNode('storey', s.id, anchor, COLORS.storey, 1.6,
            'storey ' + s.id + '\nheight: ' + fixed(s.height_m) + ' m\nfloors: ' + list(s.floors) +
            '\nrooms: ' + list(s.rooms));
    var tag = label('storey ' + s.id, COLORS.storey, Math.max(0.2, gap * 0.16));
    tag.position.copy(nodes['storey:' + s.id].position).addScaledVector(up, radius * 3.2);
    layerGroups[LAYER_OF.storey].add(tag);
  });

  // Layer names at a corner of each layer, so that the stack reads without the legend.
  LAYERS.forEach(function (l, i) {
    // The corner at the right of the initial view (the camera looks along +e1 +e2, see below),
    // away from the legend.
    var corner = new V3().addScaledVector(e1, ext.a1 + 0.08 * extent)
                         .addScaledVector(e2, ext.b0 - 0.08 * extent);
    var tag = label(l.name, '#555555', Math.max(0.2, gap * 0.15));
    tag.position.copy(lift(corner, i));
    layerGroups[i].add(tag);
  });

  // Edges: one line set per type, rebuilt when toggles change (an edge shows when its type and
  // the layers of both its ends are on).
  var drawable = G.edges.filter(function (e) { return nodes[e.source] && nodes[e.target]; });
  counts.edge = drawable.length;
  var edgeTypes = Object.keys(EDGE_COLORS);
  var edgeCounts = {};
  edgeTypes.forEach(function (t) { edgeCounts[t] = 0; });
  drawable.forEach(function (e) { edgeCounts[e.type] = (edgeCounts[e.type] || 0) + 1; });

  // ---- Legend with toggles. ----
  var state = {
    wall: true, floor: true, rooms: true, doors: true, trajectory: true, anchors: true,
    backfaces: false,
    layers: LAYERS.map(function () { return true; }), edges: {}
  };
  edgeTypes.forEach(function (t) { state.edges[t] = true; });

  function updateEdges() {
    while (groups.edges.children.length) {
      var old = groups.edges.children.pop();
      old.geometry.dispose();
    }
    edgeTypes.forEach(function (t) {
      if (!state.edges[t]) return;
      var pts = [];
      drawable.forEach(function (e) {
        var a = nodes[e.source], b = nodes[e.target];
        if (e.type !== t || !state.layers[a.layer] || !state.layers[b.layer]) return;
        pts.push(a.position, b.position);
      });
      if (pts.length) {
        groups.edges.add(new THREE.LineSegments(lineGeometry(pts),
                                                new THREE.LineBasicMaterial({color: EDGE_COLORS[t]})));
      }
    });
  }
  function applyState() {
    planeMaterials.forEach(function (m) {
      m.side = state.backfaces ? THREE.DoubleSide : THREE.FrontSide;
      m.needsUpdate = true;
    });
    ['wall', 'floor', 'rooms', 'doors', 'trajectory'].forEach(function (k) { groups[k].visible = state[k]; });
    LAYERS.forEach(function (l, i) {
      layerGroups[i].visible = state.layers[i];
      anchorGroups[i].visible = state.layers[i] && state.anchors;
    });
    updateEdges();
    render();
  }
  var toggles = document.getElementById('strux-toggles');
  function heading(text) {
    var h = document.createElement('h2');
    h.textContent = text;
    toggles.appendChild(h);
  }
  function toggle(text, color, get, set) {
    var l = document.createElement('label');
    var box = document.createElement('input');
    box.type = 'checkbox';
    box.checked = get();
    box.addEventListener('change', function () { set(box.checked); applyState(); });
    l.appendChild(box);
    var sw = document.createElement('span');
    sw.className = 'strux-swatch';
    sw.style.background = color;
    l.appendChild(sw);
    l.appendChild(document.createTextNode(text));
    toggles.appendChild(l);
  }
  function bind(obj, key) {
    return [function () { return obj[key]; }, function (v) { obj[key] = v; }];
  }
  document.getElementById('strux-title').textContent = D.title;
  heading('Map');
  [['wall', 'Walls (' + (mapCounts.wall || 0) + ')', COLORS.wall],
   ['floor', 'Floors (' + (mapCounts.floor || 0) + ')', COLORS.floor],
   ['rooms', 'Room outlines (' + G.rooms.length + ')', COLORS.room],
   ['doors', 'Doors (' + G.doors.length + ')', COLORS.door],
   ['trajectory', 'Trajectory', COLORS.trajectory],
   ['backfaces', 'Planes seen from behind', '#ffffff']].forEach(function (t) {
    var b = bind(state, t[0]);
    toggle(t[1], t[2], b[0], b[1]);
  });
  heading('Scene graph layers');
  for (var i = LAYERS.length - 1; i >= 0; --i) {
    var n = i === 2 ? counts.room + counts.door : counts[LAYERS[i].key];
    var b = bind(state.layers, i);
    toggle(LAYERS[i].name + ' (' + n + ')', LAYERS[i].color, b[0], b[1]);
  }
  var ba = bind(state, 'anchors');
  toggle('Lines to the map', '#9a9a9a', ba[0], ba[1]);
  heading('Edges');
  edgeTypes.forEach(function (t) {
    var be = bind(state.edges, t);
    toggle(t + ' (' + edgeCounts[t] + ')', EDGE_COLORS[t], be[0], be[1]);
  });
  document.getElementById(D.counts_element_id).textContent =
      JSON.stringify(counts).replace(/,/g, ', ');

  // ---- Camera and controls: look at the map and the stack of layers from above a corner. ----
  var top = layerHeight(LAYERS.length - 1);
  var target = new V3().addScaledVector(e1, (ext.a0 + ext.a1) / 2)
                       .addScaledVector(e2, (ext.b0 + ext.b1) / 2)
                       .addScaledVector(up, (ext.h0 + top) / 2);
  var camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, 0.01, 1e4);
  camera.up.copy(up);
  var size = Math.sqrt(2 * extent * extent + (top - ext.h0) * (top - ext.h0));
  var dist = 0.55 * size / Math.tan(THREE.MathUtils ? THREE.MathUtils.degToRad(22.5) : Math.PI / 8);
  var dir = new V3().addScaledVector(e1, -0.8).addScaledVector(e2, -1.0).addScaledVector(up, 0.75).normalize();
  camera.position.copy(target).addScaledVector(dir, dist);
  camera.near = dist / 500;
  camera.far = dist * 50;
  // Centre the drawing in the part of the window the legend leaves free.
  function fitView() {
    var w = window.innerWidth, h = window.innerHeight;
    var legend = document.getElementById('strux-legend').getBoundingClientRect();
    var shift = Math.min(legend.right, 0.4 * w) / 2;
    camera.aspect = w / h;
    camera.setViewOffset(w, h, -shift, 0, w, h);
    camera.updateProjectionMatrix();
  }
  fitView();
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(target);
  controls.update();

  function render() { renderer.render(scene, camera); }
  controls.addEventListener('change', render);
  window.addEventListener('resize', function () {
    fitView();
    renderer.setSize(window.innerWidth, window.innerHeight);
    render();
  });

  // ---- Click to inspect (a click is a press and release without dragging). ----
  var raycaster = new THREE.Raycaster();
  var pressed = null;
  var selected = null;
  function shown(o) {
    for (; o; o = o.parent) if (!o.visible) return false;
    return true;
  }
  renderer.domElement.addEventListener('pointerdown', function (ev) { pressed = [ev.clientX, ev.clientY]; });
  renderer.domElement.addEventListener('pointerup', function (ev) {
    if (!pressed || Math.abs(ev.clientX - pressed[0]) + Math.abs(ev.clientY - pressed[1]) > 5) return;
    var rect = renderer.domElement.getBoundingClientRect();
    var mouse = new THREE.Vector2(((ev.clientX - rect.left) / rect.width) * 2 - 1,
                                  -((ev.clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(mouse, camera);
    var hits = raycaster.intersectObjects(pickables.filter(shown), false);
    if (selected) selected.scale.multiplyScalar(1 / 1.6);
    selected = null;
    var text = 'Click a node or a plane.';
    if (hits.length) {
      var name = hits[0].object.userData.node;
      text = info[name] || name;
      var node = nodes[name];
      if (node) {
        selected = node.mesh;
        selected.scale.multiplyScalar(1.6);
      }
    }
    document.getElementById('strux-info-text').textContent = text;
    render();
  });

  applyState();
  // For scripted checks (the headless test clicks a node): read-only handles on the scene.
  window.STRUX_VIEWER = {camera: camera, renderer: renderer, nodes: nodes, counts: counts};
  document.title = D.rendered_title;
})();
