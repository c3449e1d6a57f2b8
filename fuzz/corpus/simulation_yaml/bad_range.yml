frames_per_exposure: 4
mask: { open: 5 }
