name: waypoints
engagement:
  trajectory: waypoints
  ownship_path:
    points:
      - {p_W: [0, 0, 500], speed_mps: 30}
      - {p_W: [2000, 0, 520], speed_mps: 30}
  intruder_path:
    points:
      - {p_W: [2500, 40, 510], speed_mps: 25}
      - {p_W: [0, 40, 510], speed_mps: 25}
intruder: {airframe: cessna172, model: ../../assets/models/cessna172.glb}
