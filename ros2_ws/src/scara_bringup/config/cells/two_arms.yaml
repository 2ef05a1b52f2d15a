# Two arms over a shared table (issue 37): the seed and a Cobra 600 facing each other.
# Each arm runs in its namespace (/seed, /cobra) with its tf prefix (seed/, cobra/), its
# base placed in the world frame (z up). The seed's base has +y0 up (its gravity is along
# -y0), so it is turned by roll = pi/2; the Cobra's has z0 up, and stands 1.1 m along x,
# turned by yaw = pi to face the seed: their reaches (0.65 m and 0.6 m) overlap between.
cell:
  world_frame: world
  arms:
    - name: seed
      arm: seed
      base: {xyz: [0.0, 0.0, 0.0], rpy: [1.5707963267948966, 0.0, 0.0]}
    - name: cobra
      arm: cobra600
      base: {xyz: [1.1, 0.0, 0.0], rpy: [0.0, 0.0, 3.141592653589793]}
