{ "source": { "type": "scene_folder", "path": "mexpoissing/scene ","first_frame": 2 },
  "sensor": { "bit_depth": 10 }, }, "effects2: [ , "sig_께께께께께께께께께께께께께께께께ua, {: 5 } ] }
