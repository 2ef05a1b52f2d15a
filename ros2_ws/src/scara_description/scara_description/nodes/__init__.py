"""The executables of scara_description, one module each."""
