//! The ROS 2 (Jazzy) message types setloc publishes, field for field, in declaration order
//! (the order CDR follows): `geometry_msgs/msg/PoseWithCovarianceStamped` and
//! `visualization_msgs/msg/MarkerArray` with everything they contain.
//!
//! Field lists are those of the `.msg` files of ros2/common_interfaces (Jazzy) and
//! ros2/rcl_interfaces (`builtin_interfaces`); `Marker` carries the texture and mesh fields
//! added in Iron, which setloc leaves empty but must still encode.

use crate::cdr::{CdrError, CdrReader, CdrWriter};

/// A type with a CDR encoding (message or nested structure).
pub trait CdrType: Sized {
    /// Appends the fields.
    fn write(&self, w: &mut CdrWriter);
    /// Reads the fields.
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError>;
}

/// A top-level message: a type published on a topic.
pub trait Message: CdrType {
    /// ROS type name, e.g. `geometry_msgs/msg/PoseWithCovarianceStamped`.
    const TYPE_NAME: &'static str;
    /// The name rmw_zenoh puts in key expressions and liveliness tokens: the DDS-mangled form
    /// `pkg::msg::dds_::Name_` (rmw_zenoh `TypeSupport`, inherited from rmw_fastrtps).
    const DDS_TYPE_NAME: &'static str;
    /// RIHS01 type hash (REP 2011) of the Jazzy definition: see [`crate::types`].
    const TYPE_HASH: &'static str;

    /// The whole payload: encapsulation header and fields.
    fn to_cdr(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        self.write(&mut w);
        w.into_bytes()
    }

    /// Decodes a whole payload; bytes left over are an error.
    fn from_cdr(bytes: &[u8]) -> Result<Self, CdrError> {
        let mut r = CdrReader::new(bytes)?;
        let m = Self::read(&mut r)?;
        r.finish()?;
        Ok(m)
    }
}

/// Reads a sequence whose elements take at least `min` bytes each.
fn read_seq<T: CdrType>(
    r: &mut CdrReader<'_>,
    field: &'static str,
    min: usize,
) -> Result<Vec<T>, CdrError> {
    let n = r.count(field, min)?;
    (0..n).map(|_| T::read(r)).collect()
}

fn write_seq<T: CdrType>(w: &mut CdrWriter, items: &[T]) {
    w.count(items.len());
    for t in items {
        t.write(w);
    }
}

/// `builtin_interfaces/msg/Time`: `int32 sec`, `uint32 nanosec`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, `0..1_000_000_000`.
    pub nanosec: u32,
}

impl Time {
    /// The time `t` seconds after the epoch, nanoseconds rounded down; `None` if `t` is not
    /// finite or outside what `int32` seconds can hold.
    pub fn from_secs_f64(t: f64) -> Option<Time> {
        let sec = t.floor();
        if !(f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&sec) {
            return None;
        }
        // t − ⌊t⌋ is exact; the product rounds, and may reach 1e9 just below a whole second.
        let nanosec = (((t - sec) * 1e9).floor() as u32).min(999_999_999);
        Some(Time {
            sec: sec as i32,
            nanosec,
        })
    }
}

impl CdrType for Time {
    fn write(&self, w: &mut CdrWriter) {
        w.i32(self.sec);
        w.u32(self.nanosec);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Time {
            sec: r.i32("Time.sec")?,
            nanosec: r.u32("Time.nanosec")?,
        })
    }
}

/// `builtin_interfaces/msg/Duration`: `int32 sec`, `uint32 nanosec`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Duration {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds.
    pub nanosec: u32,
}

impl CdrType for Duration {
    fn write(&self, w: &mut CdrWriter) {
        w.i32(self.sec);
        w.u32(self.nanosec);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Duration {
            sec: r.i32("Duration.sec")?,
            nanosec: r.u32("Duration.nanosec")?,
        })
    }
}

/// `std_msgs/msg/Header`: `builtin_interfaces/Time stamp`, `string frame_id`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Header {
    /// Time of the estimate.
    pub stamp: Time,
    /// Frame the coordinates are in.
    pub frame_id: String,
}

impl CdrType for Header {
    fn write(&self, w: &mut CdrWriter) {
        self.stamp.write(w);
        w.string(&self.frame_id);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Header {
            stamp: Time::read(r)?,
            frame_id: r.string("Header.frame_id")?,
        })
    }
}

/// Three `float64` named x, y, z: `geometry_msgs/msg/Point` and `geometry_msgs/msg/Vector3`
/// have the same layout.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Xyz {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/msg/Point`.
pub type Point = Xyz;
/// `geometry_msgs/msg/Vector3`.
pub type Vector3 = Xyz;

impl CdrType for Xyz {
    fn write(&self, w: &mut CdrWriter) {
        w.f64(self.x);
        w.f64(self.y);
        w.f64(self.z);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Xyz {
            x: r.f64("x")?,
            y: r.f64("y")?,
            z: r.f64("z")?,
        })
    }
}

/// `geometry_msgs/msg/Quaternion`: `float64 x, y, z, w`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    /// The identity rotation (the message's own default, `w = 1`).
    fn default() -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

impl CdrType for Quaternion {
    fn write(&self, w: &mut CdrWriter) {
        w.f64(self.x);
        w.f64(self.y);
        w.f64(self.z);
        w.f64(self.w);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Quaternion {
            x: r.f64("Quaternion.x")?,
            y: r.f64("Quaternion.y")?,
            z: r.f64("Quaternion.z")?,
            w: r.f64("Quaternion.w")?,
        })
    }
}

/// `geometry_msgs/msg/Pose`: `Point position`, `Quaternion orientation`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

impl CdrType for Pose {
    fn write(&self, w: &mut CdrWriter) {
        self.position.write(w);
        self.orientation.write(w);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Pose {
            position: Point::read(r)?,
            orientation: Quaternion::read(r)?,
        })
    }
}

/// `geometry_msgs/msg/PoseWithCovarianceStamped`: `std_msgs/Header header`,
/// `PoseWithCovariance pose` = `Pose pose`, `float64[36] covariance` (a fixed array: no count).
#[derive(Clone, Debug, PartialEq)]
pub struct PoseWithCovarianceStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The estimate.
    pub pose: Pose,
    /// Row-major 6 × 6 covariance of (x, y, z, rotation about X, about Y, about Z).
    pub covariance: [f64; 36],
}

impl CdrType for PoseWithCovarianceStamped {
    fn write(&self, w: &mut CdrWriter) {
        self.header.write(w);
        self.pose.write(w);
        for &c in &self.covariance {
            w.f64(c);
        }
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        let header = Header::read(r)?;
        let pose = Pose::read(r)?;
        let mut covariance = [0.0; 36];
        for c in &mut covariance {
            *c = r.f64("PoseWithCovariance.covariance")?;
        }
        Ok(PoseWithCovarianceStamped {
            header,
            pose,
            covariance,
        })
    }
}

impl Message for PoseWithCovarianceStamped {
    const TYPE_NAME: &'static str = "geometry_msgs/msg/PoseWithCovarianceStamped";
    const DDS_TYPE_NAME: &'static str = "geometry_msgs::msg::dds_::PoseWithCovarianceStamped_";
    const TYPE_HASH: &'static str = crate::types::POSE_WITH_COVARIANCE_STAMPED_HASH;
}

/// `std_msgs/msg/ColorRGBA`: `float32 r, g, b, a`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ColorRgba {
    /// Red, 0–1.
    pub r: f32,
    /// Green, 0–1.
    pub g: f32,
    /// Blue, 0–1.
    pub b: f32,
    /// Opacity, 0–1.
    pub a: f32,
}

impl CdrType for ColorRgba {
    fn write(&self, w: &mut CdrWriter) {
        w.f32(self.r);
        w.f32(self.g);
        w.f32(self.b);
        w.f32(self.a);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(ColorRgba {
            r: r.f32("ColorRGBA.r")?,
            g: r.f32("ColorRGBA.g")?,
            b: r.f32("ColorRGBA.b")?,
            a: r.f32("ColorRGBA.a")?,
        })
    }
}

/// `sensor_msgs/msg/CompressedImage`: `std_msgs/Header header`, `string format`,
/// `uint8[] data`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CompressedImage {
    /// Header.
    pub header: Header,
    /// `jpeg`, `png`, ...
    pub format: String,
    /// The image file.
    pub data: Vec<u8>,
}

impl CdrType for CompressedImage {
    fn write(&self, w: &mut CdrWriter) {
        self.header.write(w);
        w.string(&self.format);
        w.bytes(&self.data);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(CompressedImage {
            header: Header::read(r)?,
            format: r.string("CompressedImage.format")?,
            data: r.bytes("CompressedImage.data")?,
        })
    }
}

/// `visualization_msgs/msg/UVCoordinate`: `float32 u, v`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UvCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}

impl CdrType for UvCoordinate {
    fn write(&self, w: &mut CdrWriter) {
        w.f32(self.u);
        w.f32(self.v);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(UvCoordinate {
            u: r.f32("UVCoordinate.u")?,
            v: r.f32("UVCoordinate.v")?,
        })
    }
}

/// `visualization_msgs/msg/MeshFile`: `string filename`, `uint8[] data`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MeshFile {
    /// File name (its extension tells the format).
    pub filename: String,
    /// File contents.
    pub data: Vec<u8>,
}

impl CdrType for MeshFile {
    fn write(&self, w: &mut CdrWriter) {
        w.string(&self.filename);
        w.bytes(&self.data);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(MeshFile {
            filename: r.string("MeshFile.filename")?,
            data: r.bytes("MeshFile.data")?,
        })
    }
}

/// `visualization_msgs/msg/Marker` (Jazzy), fields in declaration order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Marker {
    /// Stamp and frame.
    pub header: Header,
    /// Namespace: with `id`, names the object.
    pub ns: String,
    /// Object id within `ns`.
    pub id: i32,
    /// Shape: [`Marker::CUBE`], ...
    pub kind: i32,
    /// [`Marker::ADD`], [`Marker::DELETE`], [`Marker::DELETEALL`].
    pub action: i32,
    /// Centre and orientation of the shape.
    pub pose: Pose,
    /// Size along each axis of the shape (full width for a cube).
    pub scale: Vector3,
    /// Colour.
    pub color: ColorRgba,
    /// How long the object lasts; 0: until replaced.
    pub lifetime: Duration,
    /// Retransform into its frame every frame.
    pub frame_locked: bool,
    /// For list and strip types.
    pub points: Vec<Point>,
    /// Per-point colours.
    pub colors: Vec<ColorRgba>,
    /// Texture URI.
    pub texture_resource: String,
    /// Embedded texture.
    pub texture: CompressedImage,
    /// Texture coordinates.
    pub uv_coordinates: Vec<UvCoordinate>,
    /// For text markers.
    pub text: String,
    /// Mesh URI.
    pub mesh_resource: String,
    /// Embedded mesh.
    pub mesh_file: MeshFile,
    /// Use the mesh's own materials.
    pub mesh_use_embedded_materials: bool,
}

impl Marker {
    /// `type`: an axis-aligned box of size `scale` centred on `pose.position`.
    pub const CUBE: i32 = 1;
    /// `action`: add or replace the object `(ns, id)`.
    pub const ADD: i32 = 0;
    /// `action`: delete the object `(ns, id)`.
    pub const DELETE: i32 = 2;
    /// `action`: delete every object of `ns` (of every namespace if `ns` is empty).
    pub const DELETEALL: i32 = 3;
}

impl CdrType for Marker {
    fn write(&self, w: &mut CdrWriter) {
        self.header.write(w);
        w.string(&self.ns);
        w.i32(self.id);
        w.i32(self.kind);
        w.i32(self.action);
        self.pose.write(w);
        self.scale.write(w);
        self.color.write(w);
        self.lifetime.write(w);
        w.bool(self.frame_locked);
        write_seq(w, &self.points);
        write_seq(w, &self.colors);
        w.string(&self.texture_resource);
        self.texture.write(w);
        write_seq(w, &self.uv_coordinates);
        w.string(&self.text);
        w.string(&self.mesh_resource);
        self.mesh_file.write(w);
        w.bool(self.mesh_use_embedded_materials);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        Ok(Marker {
            header: Header::read(r)?,
            ns: r.string("Marker.ns")?,
            id: r.i32("Marker.id")?,
            kind: r.i32("Marker.type")?,
            action: r.i32("Marker.action")?,
            pose: Pose::read(r)?,
            scale: Vector3::read(r)?,
            color: ColorRgba::read(r)?,
            lifetime: Duration::read(r)?,
            frame_locked: r.bool("Marker.frame_locked")?,
            points: read_seq(r, "Marker.points", 24)?,
            colors: read_seq(r, "Marker.colors", 16)?,
            texture_resource: r.string("Marker.texture_resource")?,
            texture: CompressedImage::read(r)?,
            uv_coordinates: read_seq(r, "Marker.uv_coordinates", 8)?,
            text: r.string("Marker.text")?,
            mesh_resource: r.string("Marker.mesh_resource")?,
            mesh_file: MeshFile::read(r)?,
            mesh_use_embedded_materials: r.bool("Marker.mesh_use_embedded_materials")?,
        })
    }
}

/// `visualization_msgs/msg/MarkerArray`: `Marker[] markers`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MarkerArray {
    /// The markers, applied in order.
    pub markers: Vec<Marker>,
}

impl CdrType for MarkerArray {
    fn write(&self, w: &mut CdrWriter) {
        write_seq(w, &self.markers);
    }
    fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
        // The smallest marker (empty strings and sequences) takes well over 64 bytes.
        Ok(MarkerArray {
            markers: read_seq(r, "MarkerArray.markers", 64)?,
        })
    }
}

impl Message for MarkerArray {
    const TYPE_NAME: &'static str = "visualization_msgs/msg/MarkerArray";
    const DDS_TYPE_NAME: &'static str = "visualization_msgs::msg::dds_::MarkerArray_";
    const TYPE_HASH: &'static str = crate::types::MARKER_ARRAY_HASH;
}
