# fuzzy system 'to_flc' (fuzzynav); format: docs/controllers.md
name: to_flc
description: >-
  Target orientation (Zhao & Lee 2017, Table 2). Inputs: the distance D to the target in robot radii and
  the heading error Psi = (odometry heading) - (bearing of the target), wrapped to [-180, 180). Outputs:
  left and right wheel speeds as fractions of v_max.
inputs:
- name: D
  unit: robot radii
  universe: [0, 30]
  terms:
    VS: [0, 0, 2.1828068009628168]
    S: [0, 2.1828068009628168, 3.973750554098091]
    M: [2.1828068009628168, 3.973750554098091, 5.670404467612938]
    B: [3.973750554098091, 5.670404467612938, 19.62832223983909]
    VB: [5.670404467612938, 19.62832223983909, 30, 30]
- name: Psi
  unit: deg
  universe: [-180, 180]
  terms:
    NB: [-180, -180, -141.3653280918163]
    NM: [-180, -141.3653280918163, -14.790653985322137]
    NS: [-141.3653280918163, -14.790653985322137, -1.3201954605864614]
    Z: [-8.134651818249552, -1.3201954605864614, 5.436365301333666]
    PS: [-1.3201954605864614, 13.126724277839912, 81.32194661014137]
    PM: [13.126724277839912, 81.32194661014137, 180]
    PB: [81.32194661014137, 180, 180]
outputs:
- name: v_L
  unit: fraction of v_max
  universe: [-1, 1]
  terms:
    NB: [-1, -1, -0.4833969817778908]
    NS: [-1, -0.4833969817778908, 0.29678534187857797]
    Z: [-0.4833969817778908, 0.29678534187857797, 0.4261500951680399]
    PS: [0.29678534187857797, 0.4261500951680399, 1]
    PB: [0.4261500951680399, 1, 1]
- name: v_R
  unit: fraction of v_max
  universe: [-1, 1]
  terms:
    NB: [-1, -1, -0.2611390749080251]
    NS: [-1, -0.2611390749080251, -0.021362439183806314]
    Z: [-0.2611390749080251, -0.021362439183806314, 0.8228664893858673]
    PS: [-0.021362439183806314, 0.8228664893858673, 1]
    PB: [0.8228664893858673, 1, 1]
rules:
  v_L:
    rows: D
    columns: Psi
    header: [NB, NM, NS, Z, PS, PM, PB]
    table:
      VS: [NB, NB, NS, PS, PS, PB, PB]
      S: [NB, NS, Z, PB, PB, PB, PB]
      M: [NB, NS, Z, PB, PB, PB, PB]
      B: [NB, NB, NS, PB, PB, PB, PB]
      VB: [NB, NB, NB, PB, PB, PB, PB]
  v_R:
    rows: D
    columns: Psi
    header: [NB, NM, NS, Z, PS, PM, PB]
    table:
      VS: [PB, PB, PS, PS, NS, NB, NB]
      S: [PB, PB, PB, PB, Z, NS, NB]
      M: [PB, PB, PB, PB, Z, NS, NB]
      B: [PB, PB, PB, PB, NS, NB, NB]
      VB: [PB, PB, PB, PB, NB, NB, NB]
