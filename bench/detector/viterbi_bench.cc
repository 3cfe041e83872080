// placeholder: filled by the detector work
