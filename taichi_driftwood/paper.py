"""The paper's constants (Shimizu, Osada and Takanashi 2006; shared/MODEL.md), named once: the DEM's
defaults (logs/params.py) and the ``paper`` preset (config/presets.py) both take them from here.
Plain numbers; this module imports nothing."""

DEM_DT = 5.0e-4  # DEM time step [s]
CONTACTS = {"k_n": 5.0e5, "k_s": 1.5e5, "eta_n": 2.0e3, "eta_s": 6.0e2}  # Eq. 4: springs [N/m], dashpots [N s/m]
C_D = 1.0  # drag coefficient of an element (Eq. 1)
C_M = 0.5  # added-mass coefficient of an element (Eq. 1)
