"""The robot description: physical parameters, the URDF written from them and the URDF read back."""
