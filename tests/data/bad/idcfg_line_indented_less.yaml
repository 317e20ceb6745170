# the first key is indented; the next top-level key is not (OpenCV would end the document there)
  parameters:
    - { name: base.effective_mass_kg, status: free }
current: readback
