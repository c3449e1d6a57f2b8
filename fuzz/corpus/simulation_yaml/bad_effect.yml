effects: [ shot_noise, shot_noise ]
