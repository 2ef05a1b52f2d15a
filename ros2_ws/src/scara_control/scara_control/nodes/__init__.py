"""The executables of scara_control, one module each."""
