//! `results.xdmf`: an XDMF 3 temporal collection that points into results.h5,
//! so that ParaView (its Xdmf3 readers) opens the frames as a time series of
//! point clouds with every field as point data, and meshio's
//! `xdmf.TimeSeriesReader` reads it (it refuses XDMF 2, and wants each
//! topology's connectivity as a data item: `H5Writer::polyvertex`).

use std::fmt::Write;

/// One frame for the XDMF index: its time, its group name and particle count.
pub struct XdmfFrame {
    pub time: f64,
    pub group: String,
    pub n: usize,
    /// Whether the frame holds each particle's smoothing length (a run with
    /// resolution levels).
    pub smoothing: bool,
}

pub fn render(h5_name: &str, frames: &[XdmfFrame]) -> String {
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" ?>\n");
    s.push_str("<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n <Domain>\n");
    s.push_str("  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    for f in frames {
        let n = f.n;
        let path = |name: &str| format!("{h5_name}:/frames/{}/{name}", f.group);
        let _ = writeln!(
            s,
            "   <Grid Name=\"frame{}\" GridType=\"Uniform\">",
            f.group
        );
        let _ = writeln!(s, "    <Time Value=\"{:.9e}\"/>", f.time);
        let _ = writeln!(s, "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\">");
        let _ = writeln!(
            s,
            "     <DataItem Dimensions=\"{n}\" NumberType=\"UInt\" Precision=\"4\" Format=\"HDF\">{h5_name}:/{}</DataItem>",
            crate::h5::H5Writer::polyvertex_name(n)
        );
        s.push_str("    </Topology>\n");
        let _ = writeln!(s, "    <Geometry GeometryType=\"XY\">");
        let _ = writeln!(
            s,
            "     <DataItem Dimensions=\"{n} 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}</DataItem>",
            path("position")
        );
        s.push_str("    </Geometry>\n");
        for (name, dims, ty, prec, kind) in [
            ("velocity", format!("{n} 2"), "Float", 8, "Vector"),
            ("density", format!("{n}"), "Float", 8, "Scalar"),
            ("pressure", format!("{n}"), "Float", 8, "Scalar"),
            ("mass", format!("{n}"), "Float", 8, "Scalar"),
            ("kind", format!("{n}"), "UChar", 1, "Scalar"),
            ("id", format!("{n}"), "UInt", 4, "Scalar"),
            ("smoothing_length", format!("{n}"), "Float", 8, "Scalar"),
        ] {
            if name == "smoothing_length" && !f.smoothing {
                continue;
            }
            let _ = writeln!(
                s,
                "    <Attribute Name=\"{name}\" AttributeType=\"{kind}\" Center=\"Node\">"
            );
            let _ = writeln!(
                s,
                "     <DataItem Dimensions=\"{dims}\" NumberType=\"{ty}\" Precision=\"{prec}\" Format=\"HDF\">{}</DataItem>",
                path(name)
            );
            s.push_str("    </Attribute>\n");
        }
        s.push_str("   </Grid>\n");
    }
    s.push_str("  </Grid>\n </Domain>\n</Xdmf>\n");
    s
}
