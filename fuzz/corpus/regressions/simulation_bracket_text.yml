name: "[card"
source: { type: video, path: "}clip.avi" }
