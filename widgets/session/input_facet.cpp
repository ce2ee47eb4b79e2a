// The Workbench's input facet: each method forwards to the Workbench that owns the facet, where
// the work and its state live (workbench.cpp, workbench_session.cpp).
#include "session/input_facet.h"

#include "session/workbench.h"

namespace gw::ui {

Status WorkbenchInputFacet::open(const QStringList& paths, const sensors::TopicChoice& topics) {
  return wb_.open(paths, topics);
}
const document::OpenedInput* WorkbenchInputFacet::opened() const { return wb_.input_ ? &*wb_.input_ : nullptr; }
int WorkbenchInputFacet::frameCount() const { return wb_.frameCount(); }
int WorkbenchInputFacet::frameIndex() const { return wb_.frameIndex_; }
double WorkbenchInputFacet::frameRateHz() const { return wb_.frameRateHz(); }
bool WorkbenchInputFacet::showFrame(int index) { return wb_.showFrame(index); }
bool WorkbenchInputFacet::perceiving() const { return wb_.perceiving(); }
Status WorkbenchInputFacet::openLive(const QString& url, const rosbridge::RosLiveSourceSettings& topics,
                                     LiveProtocol protocol) {
  return wb_.openLive(url, topics, protocol);
}
bool WorkbenchInputFacet::live() const { return wb_.live_.isOpen(); }
const transport::LiveFrameSource* WorkbenchInputFacet::liveSource() const { return wb_.live_.source(); }
Status WorkbenchInputFacet::saveSession(const QString& path) { return wb_.saveSession(path); }
QString WorkbenchInputFacet::sessionFile() const { return wb_.sessionFile_; }
void WorkbenchInputFacet::setDiscardConfirmation(std::function<bool(const QString&)> confirm) {
  wb_.confirmDiscard_ = std::move(confirm);
}
bool WorkbenchInputFacet::hasUnsentEdits() const { return wb_.hasUnsentEdits(); }
Status WorkbenchInputFacet::openSession(const QString& path) { return wb_.openSession(path); }
Status WorkbenchInputFacet::openArchivedSession(std::int64_t sessionId) { return wb_.openArchivedSession(sessionId); }
Result<std::vector<std::pair<std::int64_t, QString>>> WorkbenchInputFacet::archivedSessions() const {
  return wb_.archivedSessions();
}
QString WorkbenchInputFacet::archivePath() const { return wb_.archivePath(); }

}  // namespace gw::ui
