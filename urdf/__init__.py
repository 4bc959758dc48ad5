"""Robot descriptions bundled with fjmanip (installed as ``fjmanip.urdf``)."""
