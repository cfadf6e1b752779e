// page.js - runs MediaPipe Pose (the legacy @mediapipe/pose solution, BlazePose GHUM 3D) over a list of
// frame URLs, in order, as a video (tracking mode, landmark smoothing on: the package's defaults for video).
// Frame i is sent with the timestamp i * frameMs (the video's own clock, so that the landmark smoothing
// sees the clip's frame rate rather than the speed of software WebGL).
// run.mjs calls window.runPose(modelComplexity, urls, frameMs); it resolves to
//   {frames: [{landmarks: [[x_px, y_px, z, visibility] x 33] or null, ms}], width, height, seconds}
// with x, y in image pixels (x right, y down, from the image's top-left corner), z MediaPipe's relative
// depth in the same scale as x (smaller = nearer the camera, the hips' midpoint at 0).
'use strict';

function loadImage(url) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error('cannot load ' + url));
    img.src = url;
  });
}

window.runPose = async function (complexity, urls, frameMs) {
  let last = null;
  const pose = new Pose({locateFile: (file) => '/mp/' + file});
  pose.setOptions({
    modelComplexity: complexity,
    selfieMode: false,
    smoothLandmarks: true,
    enableSegmentation: false,
    minDetectionConfidence: 0.5,
    minTrackingConfidence: 0.5,
  });
  pose.onResults((r) => { last = r; });
  await pose.initialize();
  const frames = [];
  let width = 0, height = 0;
  const t0 = performance.now();
  for (let i = 0; i < urls.length; ++i) {
    const img = await loadImage(urls[i]);
    width = img.naturalWidth;
    height = img.naturalHeight;
    last = null;
    const s = performance.now();
    await pose.send({image: img}, i * frameMs);
    const ms = performance.now() - s;
    const lm = last && last.poseLandmarks ? last.poseLandmarks : null;
    frames.push({
      landmarks: lm ? lm.map((p) => [p.x * width, p.y * height, p.z * width, p.visibility ?? 0]) : null,
      ms,
    });
  }
  const seconds = (performance.now() - t0) / 1000;
  await pose.close();
  return {frames, width, height, seconds, version: typeof VERSION !== 'undefined' ? VERSION : null};
};
