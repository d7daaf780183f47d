// An FMI 3.0 Co-Simulation tracker FMU written as an outside author would write one: C++ against
// the FMI 3.0 headers (the ones FMPy ships) and OpenCV's pyramidal Lucas-Kanade optical flow. It
// shares no code with marths; it reads the camera frames the marths plant outputs as Binary
// (docs/MODEL.md "Tracker": the frame header) and outputs the node's displacement and rotation
// with the same variable names as marths' tracker.fmu, so an SSP file can swap one for the other.
//
// Method: in the reference frame (frame index 0) OpenCV picks corners (goodFeaturesToTrack,
// refined by cornerSubPix) inside a ROI centred on the sensor; every later frame tracks them from
// the reference frame with calcOpticalFlowPyrLK, starting from where they were in the previous
// frame. The points are undistorted (Brown-Conrady, OpenCV's iteration) and scaled by the
// distance to the face, a least-squares rigid motion (rotation phi, translation t) is fitted
// between the reference and the current points, and with c the face point under the ROI's centre
//   x_c = (R(phi) c + t - c).x,   theta = -phi   (image y points down),
//   x_node = x_c + (1 - cos theta) lever_x + sin theta lever_y.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "fmi3Functions.h"

namespace {

enum Vr : fmi3ValueReference {
    IMAGE = 0, X_CAMERA, THETA_CAMERA, FRAME,
    FX, FY, CX, CY, K1, K2, K3, P1, P2, DISTANCE, LEVER_X, LEVER_Y,
    ROI_WIDTH, ROI_HEIGHT, CALIBRATION, TIME,
};
const fmi3ValueReference FIRST_REAL = FX, LAST_REAL = LEVER_Y;
const char* TOKEN = "{opencv-tracker-3b1f0a52-5d7e-4f0b-9a57-0c2f4e6d8a11}";

enum class State { Instantiated, Initialization, Step, Terminated, Error };

struct Instance {
    std::string name;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    State state = State::Instantiated;
    // parameters (defaults as in modelDescription.xml)
    double real[LAST_REAL + 1];
    int roi[2];
    std::string calibration;
    // input
    std::vector<uint8_t> image;
    double time = 0;
    // outputs
    double x = 0, theta = 0;
    int frame = 0;
    // tracking
    bool has_reference = false;
    int last_index = -1;
    cv::Mat reference;
    std::vector<cv::Point2f> ref_pts, prev_pts;
    cv::Point2d centre;
};

void say(Instance* c, fmi3Status s, const char* category, const std::string& msg) {
    if (c && c->log) c->log(c->env, s, category, msg.c_str());
}

fmi3Status fail(Instance* c, const std::string& msg) {
    say(c, fmi3Error, "logStatusError", msg);
    return fmi3Error;
}

fmi3Status refuse(fmi3Instance instance, const char* fn, const char* why) {
    return fail(static_cast<Instance*>(instance), std::string(fn) + " is not supported: " + why);
}

uint32_t le32(const uint8_t* p) { return p[0] | (p[1] << 8) | (p[2] << 16) | (uint32_t(p[3]) << 24); }
uint16_t le16(const uint8_t* p) { return uint16_t(p[0] | (p[1] << 8)); }

const size_t HEADER = 20;

// Undistorted normalised coordinates of pixel p (OpenCV's undistortPoints iteration).
cv::Point2d undistort(const Instance* c, cv::Point2d p) {
    const double* r = c->real;
    double x0 = (p.x - r[CX]) / r[FX], y0 = (p.y - r[CY]) / r[FY], x = x0, y = y0;
    for (int i = 0; i < 20; ++i) {
        double r2 = x * x + y * y;
        double icdist = 1.0 / (1.0 + ((r[K3] * r2 + r[K2]) * r2 + r[K1]) * r2);
        double dx = 2 * r[P1] * x * y + r[P2] * (r2 + 2 * x * x);
        double dy = r[P1] * (r2 + 2 * y * y) + 2 * r[P2] * x * y;
        x = (x0 - dx) * icdist;
        y = (y0 - dy) * icdist;
    }
    return {x * r[DISTANCE], y * r[DISTANCE]};
}

// Decode the frame header; the whole-sensor picture (zero outside the drawn window).
bool decode(Instance* c, cv::Mat& sensor, int& index) {
    const std::vector<uint8_t>& b = c->image;
    if (b.size() < HEADER || std::memcmp(b.data(), "MGF1", 4) != 0) {
        fail(c, "image is not a marths camera frame (no MGF1 header): connect it to the plant's image output");
        return false;
    }
    index = int(le32(&b[4]));
    int sw = le16(&b[8]), sh = le16(&b[10]), x0 = le16(&b[12]), y0 = le16(&b[14]);
    int w = le16(&b[16]), h = le16(&b[18]);
    if (b.size() != HEADER + size_t(w) * h || x0 + w > sw || y0 + h > sh) {
        fail(c, "image: the header's window does not match the pixels that follow it");
        return false;
    }
    sensor = cv::Mat::zeros(sh, sw, CV_8U);
    cv::Mat window(h, w, CV_8U, const_cast<uint8_t*>(&b[HEADER]));
    window.copyTo(sensor(cv::Rect(x0, y0, w, h)));
    return true;
}

fmi3Status take_reference(Instance* c, const cv::Mat& img) {
    int w = c->roi[0], h = c->roi[1];
    c->centre = {(img.cols - 1) / 2.0, (img.rows - 1) / 2.0};
    cv::Rect roi(int(std::lround(c->centre.x - (w - 1) / 2.0)), int(std::lround(c->centre.y - (h - 1) / 2.0)), w, h);
    if (roi.x < 0 || roi.y < 0 || roi.x + w > img.cols || roi.y + h > img.rows)
        return fail(c, "roi_width x roi_height is larger than the camera's picture; make it smaller");
    std::vector<cv::Point2f> pts;
    cv::goodFeaturesToTrack(img(roi), pts, 300, 0.01, 4.0);
    if (pts.size() < 8)
        return fail(c, "the reference frame has too few corners in the ROI to track; enlarge the ROI");
    for (auto& p : pts) p += cv::Point2f(float(roi.x), float(roi.y));
    cv::cornerSubPix(img, pts, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 40, 1e-4));
    c->reference = img.clone();
    c->ref_pts = pts;
    c->prev_pts = pts;
    c->has_reference = true;
    c->x = c->theta = 0;
    c->frame = 0;
    return fmi3OK;
}

fmi3Status track(Instance* c, const cv::Mat& img, int index) {
    std::vector<cv::Point2f> cur = c->prev_pts;
    std::vector<uint8_t> ok;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(c->reference, img, c->ref_pts, cur, ok, err, cv::Size(21, 21), 3,
                             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-4),
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    std::vector<cv::Point2d> a, b;
    for (size_t i = 0; i < cur.size(); ++i)
        if (ok[i]) {
            a.push_back(undistort(c, cv::Point2d(c->ref_pts[i])));
            b.push_back(undistort(c, cv::Point2d(cur[i])));
        }
    if (a.size() < 6)
        return fail(c, "lost track: fewer than 6 of the ROI's corners were found in frame " + std::to_string(index));
    cv::Point2d ma(0, 0), mb(0, 0);
    for (size_t i = 0; i < a.size(); ++i) { ma += a[i]; mb += b[i]; }
    ma *= 1.0 / a.size();
    mb *= 1.0 / b.size();
    double s = 0, k = 0;  // sum a x b and sum a . b of the centred points
    for (size_t i = 0; i < a.size(); ++i) {
        cv::Point2d p = a[i] - ma, q = b[i] - mb;
        s += p.x * q.y - p.y * q.x;
        k += p.x * q.x + p.y * q.y;
    }
    double phi = std::atan2(s, k), cp = std::cos(phi), sp = std::sin(phi);
    cv::Point2d t(mb.x - (cp * ma.x - sp * ma.y), mb.y - (sp * ma.x + cp * ma.y));
    cv::Point2d ctr = undistort(c, c->centre);
    double xc = cp * ctr.x - sp * ctr.y + t.x - ctr.x;
    c->theta = -phi;
    c->x = xc + (1 - std::cos(c->theta)) * c->real[LEVER_X] + std::sin(c->theta) * c->real[LEVER_Y];
    c->frame = index;
    c->prev_pts = cur;
    return fmi3OK;
}

// Track the input frame if it is new (frame 0 is the reference).
fmi3Status update(Instance* c) {
    if (c->image.empty()) return fmi3OK;
    cv::Mat img;
    int index;
    if (!decode(c, img, index)) return fmi3Error;
    if (index == c->last_index) return fmi3OK;
    fmi3Status s;
    if (index == 0) s = take_reference(c, img);
    else if (!c->has_reference)
        return fail(c, "frame " + std::to_string(index) + " arrived before the reference frame 0: the host must pass the plant's image at initialization");
    else s = track(c, img, index);
    if (s == fmi3OK) c->last_index = index;
    return s;
}

Instance* inst(fmi3Instance i) { return static_cast<Instance*>(i); }

// The start values of modelDescription.xml: the renderer's lens at 320 x 240 px, 375 mm away.
void defaults(Instance* c) {
    double* r = c->real;
    std::fill(r, r + LAST_REAL + 1, 0.0);
    r[FX] = 923.365; r[FY] = 923.802; r[CX] = 159.5; r[CY] = 119.5;
    r[K1] = -0.008; r[K2] = 0.074; r[DISTANCE] = 0.375;
    c->roi[0] = 250;
    c->roi[1] = 190;
    c->calibration = "renderer lens (exact)";
}

bool settable(Instance* c, fmi3ValueReference vr) {
    if (vr == IMAGE) return c->state != State::Terminated;
    return c->state == State::Instantiated || c->state == State::Initialization;
}

fmi3Status bad_vr(Instance* c, const char* fn, fmi3ValueReference vr) {
    return fail(c, std::string(fn) + ": value reference " + std::to_string(vr) + " is not a variable of that type, or cannot be set now");
}

}  // namespace

extern "C" {

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean, size_t, const fmi3String[]) {
    return instance ? fmi3OK : fmi3Error;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                          fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    if (log) log(env, fmi3Error, "logStatusError", "opencv_tracker is a co-simulation FMU only");
    return nullptr;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken, fmi3String,
                                         fmi3Boolean, fmi3Boolean, fmi3Boolean eventModeUsed, fmi3Boolean,
                                         const fmi3ValueReference[], size_t, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback) {
    if (!instantiationToken || std::strcmp(instantiationToken, TOKEN) != 0 || eventModeUsed) {
        if (log) log(env, fmi3Error, "logStatusError", "instantiationToken does not match, or event mode was asked for (hasEventMode is false)");
        return nullptr;
    }
    Instance* c = new Instance;
    c->name = instanceName ? instanceName : "";
    c->env = env;
    c->log = log;
    defaults(c);
    return c;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                               fmi3ClockUpdateCallback, fmi3LockPreemptionCallback,
                                               fmi3UnlockPreemptionCallback) {
    if (log) log(env, fmi3Error, "logStatusError", "opencv_tracker is a co-simulation FMU only");
    return nullptr;
}

void fmi3FreeInstance(fmi3Instance instance) { delete inst(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean, fmi3Float64, fmi3Float64 startTime, fmi3Boolean, fmi3Float64) {
    Instance* c = inst(instance);
    if (!c || c->state != State::Instantiated) return fail(c, "fmi3EnterInitializationMode: not in the instantiated state");
    c->time = startTime;
    c->state = State::Initialization;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    Instance* c = inst(instance);
    if (!c || c->state != State::Initialization) return fail(c, "fmi3ExitInitializationMode: not in initialization mode");
    fmi3Status s = update(c);
    c->state = s == fmi3OK ? State::Step : State::Error;
    return s;
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    Instance* c = inst(instance);
    if (!c || c->state != State::Step) return fail(c, "fmi3Terminate: not in step mode");
    c->state = State::Terminated;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    Instance* c = inst(instance);
    if (!c) return fmi3Error;
    Instance fresh;
    fresh.name = c->name;
    fresh.env = c->env;
    fresh.log = c->log;
    defaults(&fresh);
    *c = fresh;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t) {
    Instance* c = inst(instance);
    if (!c) return fmi3Error;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] == TIME) v[i] = c->time;
        else if (vr[i] == X_CAMERA) v[i] = c->x;
        else if (vr[i] == THETA_CAMERA) v[i] = c->theta;
        else if (vr[i] >= FIRST_REAL && vr[i] <= LAST_REAL) v[i] = c->real[vr[i]];
        else return bad_vr(c, "fmi3GetFloat64", vr[i]);
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t) {
    Instance* c = inst(instance);
    if (!c) return fmi3Error;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] < FIRST_REAL || vr[i] > LAST_REAL || !settable(c, vr[i])) return bad_vr(c, "fmi3SetFloat64", vr[i]);
        if (!std::isfinite(v[i])) return fail(c, "fmi3SetFloat64: a parameter is not a finite number");
        c->real[vr[i]] = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Int32 v[], size_t) {
    Instance* c = inst(instance);
    if (!c) return fmi3Error;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] == FRAME) v[i] = c->frame;
        else if (vr[i] == ROI_WIDTH || vr[i] == ROI_HEIGHT) v[i] = c->roi[vr[i] - ROI_WIDTH];
        else return bad_vr(c, "fmi3GetInt32", vr[i]);
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Int32 v[], size_t) {
    Instance* c = inst(instance);
    if (!c) return fmi3Error;
    for (size_t i = 0; i < n; ++i) {
        if ((vr[i] != ROI_WIDTH && vr[i] != ROI_HEIGHT) || !settable(c, vr[i])) return bad_vr(c, "fmi3SetInt32", vr[i]);
        if (v[i] < 16) return fail(c, "roi_width and roi_height must be at least 16 px");
        c->roi[vr[i] - ROI_WIDTH] = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3String v[], size_t) {
    Instance* c = inst(instance);
    if (!c) return fmi3Error;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] != CALIBRATION) return bad_vr(c, "fmi3GetString", vr[i]);
        v[i] = c->calibration.c_str();
    }
    return fmi3OK;
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3String v[], size_t) {
    Instance* c = inst(instance);
    if (!c) return fmi3Error;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] != CALIBRATION || !settable(c, vr[i]) || !v[i]) return bad_vr(c, "fmi3SetString", vr[i]);
        c->calibration = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, size_t sizes[], fmi3Binary v[], size_t) {
    Instance* c = inst(instance);
    if (!c) return fmi3Error;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] != IMAGE) return bad_vr(c, "fmi3GetBinary", vr[i]);
        sizes[i] = c->image.size();
        v[i] = c->image.data();
    }
    return fmi3OK;
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const size_t sizes[], const fmi3Binary v[], size_t) {
    Instance* c = inst(instance);
    if (!c) return fmi3Error;
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] != IMAGE || !settable(c, vr[i]) || (!v[i] && sizes[i])) return bad_vr(c, "fmi3SetBinary", vr[i]);
        c->image.assign(v[i], v[i] + sizes[i]);
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean, fmi3Boolean* eventHandlingNeeded,
                      fmi3Boolean* terminateSimulation, fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime) {
    Instance* c = inst(instance);
    if (!c || c->state != State::Step) return fail(c, "fmi3DoStep: not in step mode");
    if (!(h > 0)) return fail(c, "fmi3DoStep: the communication step must be positive");
    *eventHandlingNeeded = *terminateSimulation = *earlyReturn = false;
    fmi3Status s = update(c);
    *lastSuccessfulTime = s == fmi3OK ? t + h : t;
    if (s == fmi3OK) c->time = t + h;
    if (s != fmi3OK) c->state = State::Error;
    return s;
}

#define NUMERIC_UNSUPPORTED(fn, T, CONST)                                                        \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference[], size_t n, CONST T[], size_t) { \
        return n == 0 ? fmi3OK : refuse(instance, #fn, "the FMU has no variables of this type");  \
    }
NUMERIC_UNSUPPORTED(fmi3GetFloat32, fmi3Float32, )
NUMERIC_UNSUPPORTED(fmi3GetInt8, fmi3Int8, )
NUMERIC_UNSUPPORTED(fmi3GetUInt8, fmi3UInt8, )
NUMERIC_UNSUPPORTED(fmi3GetInt16, fmi3Int16, )
NUMERIC_UNSUPPORTED(fmi3GetUInt16, fmi3UInt16, )
NUMERIC_UNSUPPORTED(fmi3GetUInt32, fmi3UInt32, )
NUMERIC_UNSUPPORTED(fmi3GetInt64, fmi3Int64, )
NUMERIC_UNSUPPORTED(fmi3GetUInt64, fmi3UInt64, )
NUMERIC_UNSUPPORTED(fmi3GetBoolean, fmi3Boolean, )
NUMERIC_UNSUPPORTED(fmi3SetFloat32, fmi3Float32, const)
NUMERIC_UNSUPPORTED(fmi3SetInt8, fmi3Int8, const)
NUMERIC_UNSUPPORTED(fmi3SetUInt8, fmi3UInt8, const)
NUMERIC_UNSUPPORTED(fmi3SetInt16, fmi3Int16, const)
NUMERIC_UNSUPPORTED(fmi3SetUInt16, fmi3UInt16, const)
NUMERIC_UNSUPPORTED(fmi3SetUInt32, fmi3UInt32, const)
NUMERIC_UNSUPPORTED(fmi3SetInt64, fmi3Int64, const)
NUMERIC_UNSUPPORTED(fmi3SetUInt64, fmi3UInt64, const)
NUMERIC_UNSUPPORTED(fmi3SetBoolean, fmi3Boolean, const)

#define UNSUPPORTED(fn, params, why) \
    fmi3Status fn params { return refuse(instance, #fn, why); }
UNSUPPORTED(fmi3GetClock, (fmi3Instance instance, const fmi3ValueReference[], size_t, fmi3Clock[]), "no clocks")
UNSUPPORTED(fmi3SetClock, (fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3Clock[]), "no clocks")
UNSUPPORTED(fmi3EnterEventMode, (fmi3Instance instance), "hasEventMode is false")
UNSUPPORTED(fmi3GetNumberOfVariableDependencies, (fmi3Instance instance, fmi3ValueReference, size_t*), "no dependency information")
UNSUPPORTED(fmi3GetVariableDependencies, (fmi3Instance instance, fmi3ValueReference, size_t[], fmi3ValueReference[], size_t[], fmi3DependencyKind[], size_t), "no dependency information")
UNSUPPORTED(fmi3GetFMUState, (fmi3Instance instance, fmi3FMUState*), "canGetAndSetFMUState is false")
UNSUPPORTED(fmi3SetFMUState, (fmi3Instance instance, fmi3FMUState), "canGetAndSetFMUState is false")
UNSUPPORTED(fmi3FreeFMUState, (fmi3Instance instance, fmi3FMUState*), "canGetAndSetFMUState is false")
UNSUPPORTED(fmi3SerializedFMUStateSize, (fmi3Instance instance, fmi3FMUState, size_t*), "canSerializeFMUState is false")
UNSUPPORTED(fmi3SerializeFMUState, (fmi3Instance instance, fmi3FMUState, fmi3Byte[], size_t), "canSerializeFMUState is false")
UNSUPPORTED(fmi3DeserializeFMUState, (fmi3Instance instance, const fmi3Byte[], size_t, fmi3FMUState*), "canSerializeFMUState is false")
UNSUPPORTED(fmi3GetDirectionalDerivative, (fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3ValueReference[], size_t, const fmi3Float64[], size_t, fmi3Float64[], size_t), "providesDirectionalDerivatives is false")
UNSUPPORTED(fmi3GetAdjointDerivative, (fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3ValueReference[], size_t, const fmi3Float64[], size_t, fmi3Float64[], size_t), "providesAdjointDerivatives is false")
UNSUPPORTED(fmi3EnterConfigurationMode, (fmi3Instance instance), "no structural parameters")
UNSUPPORTED(fmi3ExitConfigurationMode, (fmi3Instance instance), "no structural parameters")
UNSUPPORTED(fmi3GetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference[], size_t, fmi3Float64[], fmi3IntervalQualifier[]), "no clocks")
UNSUPPORTED(fmi3GetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[], fmi3IntervalQualifier[]), "no clocks")
UNSUPPORTED(fmi3GetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference[], size_t, fmi3Float64[]), "no clocks")
UNSUPPORTED(fmi3GetShiftFraction, (fmi3Instance instance, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[]), "no clocks")
UNSUPPORTED(fmi3SetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3Float64[]), "no clocks")
UNSUPPORTED(fmi3SetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[]), "no clocks")
UNSUPPORTED(fmi3SetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3Float64[]), "no clocks")
UNSUPPORTED(fmi3SetShiftFraction, (fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[]), "no clocks")
UNSUPPORTED(fmi3EvaluateDiscreteStates, (fmi3Instance instance), "hasEventMode is false")
UNSUPPORTED(fmi3UpdateDiscreteStates, (fmi3Instance instance, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*, fmi3Float64*), "hasEventMode is false")
UNSUPPORTED(fmi3EnterContinuousTimeMode, (fmi3Instance instance), "co-simulation only")
UNSUPPORTED(fmi3CompletedIntegratorStep, (fmi3Instance instance, fmi3Boolean, fmi3Boolean*, fmi3Boolean*), "co-simulation only")
UNSUPPORTED(fmi3SetTime, (fmi3Instance instance, fmi3Float64), "co-simulation only")
UNSUPPORTED(fmi3SetContinuousStates, (fmi3Instance instance, const fmi3Float64[], size_t), "co-simulation only")
UNSUPPORTED(fmi3GetContinuousStateDerivatives, (fmi3Instance instance, fmi3Float64[], size_t), "co-simulation only")
UNSUPPORTED(fmi3GetEventIndicators, (fmi3Instance instance, fmi3Float64[], size_t), "co-simulation only")
UNSUPPORTED(fmi3GetContinuousStates, (fmi3Instance instance, fmi3Float64[], size_t), "co-simulation only")
UNSUPPORTED(fmi3GetNominalsOfContinuousStates, (fmi3Instance instance, fmi3Float64[], size_t), "co-simulation only")
UNSUPPORTED(fmi3GetNumberOfEventIndicators, (fmi3Instance instance, size_t*), "co-simulation only")
UNSUPPORTED(fmi3GetNumberOfContinuousStates, (fmi3Instance instance, size_t*), "co-simulation only")
UNSUPPORTED(fmi3EnterStepMode, (fmi3Instance instance), "hasEventMode is false: ExitInitializationMode enters step mode")
UNSUPPORTED(fmi3GetOutputDerivatives, (fmi3Instance instance, const fmi3ValueReference[], size_t, const fmi3Int32[], fmi3Float64[], size_t), "maxOutputDerivativeOrder is 0")
UNSUPPORTED(fmi3ActivateModelPartition, (fmi3Instance instance, fmi3ValueReference, fmi3Float64), "scheduled execution is not supported")

}  // extern "C"
