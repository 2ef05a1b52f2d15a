"""The executables of scara_viz, one module each."""
