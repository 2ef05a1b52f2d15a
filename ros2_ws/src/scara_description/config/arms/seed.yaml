# The seed: the PRRP SCARA of the course report, the suite's default arm.
# Its numbers are config/scara.yaml's (they come from the report, corrected where
# DESIGN §1 says); this preset adds nothing, so `--arm seed` is the default arm.
/**:
  ros__parameters:
    robot:
      dh:
        convention: standard
