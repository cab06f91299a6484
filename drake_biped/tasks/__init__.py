"""Controller tasks: what the one QP controller (systems/qp_controller.py) tracks, with which
contacts, CLF terms and QP blocks. One module per task; `registry.py` says what each wires."""
