"""Declared programs of grasp-opt, one module per formulation (installed as
``grasp_opt.formulations``; see :mod:`grasp_opt.formulation` for the registry)."""
