export {
  WebGLRenderer, Scene, PerspectiveCamera, BoxGeometry, CylinderGeometry, SphereGeometry,
  MeshLambertMaterial, MeshBasicMaterial, LineBasicMaterial, LineDashedMaterial, Line, LineSegments,
  BufferGeometry, Float32BufferAttribute, Mesh, Group, AmbientLight, DirectionalLight,
  Vector3, Quaternion, Euler, Color, GridHelper, EdgesGeometry, Matrix4,
} from 'three';
export { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
